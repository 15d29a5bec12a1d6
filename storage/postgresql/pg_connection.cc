#include "storage/postgresql/pg_connection.h"

#include <pqxx/pqxx>

#include <stdexcept>

#include "core/common/error.h"

namespace fftune::storage::postgresql {

StorageError::Kind error_kind(const std::string& sqlstate) noexcept {
  using Kind = StorageError::Kind;
  if (sqlstate.size() != 5) return Kind::kInternal;
  const std::string category = sqlstate.substr(0, 2);
  if (category == "08") return Kind::kUnavailable;
  if (category == "23") return Kind::kConflict;
  if (sqlstate == "53100") return Kind::kFull;
  if (sqlstate == "53200" || sqlstate == "53300") return Kind::kUnavailable;
  if (sqlstate == "57P01" || sqlstate == "57P02" || sqlstate == "57P03" || sqlstate == "57014") {
    return Kind::kUnavailable;
  }
  if (sqlstate == "55P03" || sqlstate == "40001" || sqlstate == "40P01" || sqlstate == "25006") {
    return Kind::kUnavailable;
  }
  if (sqlstate == "XX001" || sqlstate == "XX002") return Kind::kCorrupt;
  return Kind::kInternal;
}

bool is_connection_loss(const std::exception& error) noexcept {
  if (dynamic_cast<const pqxx::broken_connection*>(&error) != nullptr) return true;
  if (const auto* sql = dynamic_cast<const pqxx::sql_error*>(&error)) {
    const std::string& state = sql->sqlstate();
    return state.starts_with("08") || state == "57P01" || state == "57P02" || state == "57P03";
  }
  return false;
}

namespace {

// libpqxx messages end in a newline and may carry a DETAIL line; keep them on one line.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (char& c : text) {
    if (c == '\n') c = ' ';
  }
  return text;
}

}  // namespace

void rethrow_as_storage_error(const std::string& context) {
  try {
    throw;
  } catch (const StorageError&) {
    throw;
  } catch (const std::invalid_argument&) {  // fftune::InvalidArgument and programming errors
    throw;
  } catch (const pqxx::in_doubt_error& error) {
    throw StorageError(StorageError::Kind::kUnavailable,
                       "postgresql: " + context + ": the connection was lost while committing; the write may or may "
                                                  "not have been stored: " + one_line(error.what()));
  } catch (const pqxx::broken_connection& error) {
    throw StorageError(StorageError::Kind::kUnavailable,
                       "postgresql: " + context + ": connection lost: " + one_line(error.what()));
  } catch (const pqxx::sql_error& error) {
    throw StorageError(error_kind(error.sqlstate()), "postgresql: " + context + ": " + one_line(error.what()) +
                                                         " (SQLSTATE " + error.sqlstate() + ")");
  } catch (const pqxx::failure& error) {
    throw StorageError(StorageError::Kind::kInternal, "postgresql: " + context + ": " + one_line(error.what()));
  } catch (const pqxx::conversion_error& error) {
    throw StorageError(StorageError::Kind::kCorrupt, "postgresql: " + context + ": " + one_line(error.what()));
  } catch (const pqxx::usage_error& error) {
    throw StorageError(StorageError::Kind::kInternal, "postgresql: " + context + ": " + one_line(error.what()));
  }
}

Connection::Connection(const std::string& url, const SessionSettings& settings) {
  try {
    connection_ = std::make_unique<pqxx::connection>(url);
    pqxx::nontransaction session(*connection_);
    session.exec("SET client_min_messages = warning");
    session.exec("SET TimeZone = 'UTC'");
    session.exec("SET lock_timeout = " + std::to_string(settings.lock_timeout.count()));
  } catch (const pqxx::broken_connection& error) {
    throw StorageError(StorageError::Kind::kUnavailable,
                       "postgresql: cannot connect to " + redact_url(url) + ": " + one_line(error.what()));
  } catch (...) {
    rethrow_as_storage_error("open " + redact_url(url));
  }
}

Connection::~Connection() = default;

int Connection::backend_pid() const { return connection_->backendpid(); }

}  // namespace fftune::storage::postgresql
