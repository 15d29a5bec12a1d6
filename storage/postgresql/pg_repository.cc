#include "storage/postgresql/pg_repository.h"

#include <stdexcept>

#include "core/common/error.h"
#include "storage/postgresql/pg_migrations.h"
#include "storage/postgresql/pg_repository_internal.h"

namespace fftune::storage::postgresql {

PostgresRepository::PostgresRepository(std::string url, PostgresOptions options)
    : url_(with_default_parameter(url, "connect_timeout",
                                  std::to_string(std::max<long long>(
                                      1, std::chrono::ceil<std::chrono::seconds>(options.timeout).count())))),
      clock_(options.clock ? std::move(options.clock) : Clock(system_clock_utc_iso8601)) {
  if (options.max_connections < 1) {
    throw std::invalid_argument("postgresql: max_connections must be >= 1, got " +
                                std::to_string(options.max_connections));
  }
  const SessionSettings settings{options.timeout};
  auto first = std::make_unique<Connection>(url_, settings);
  apply_migrations(*first, clock_);
  pool_ = std::make_unique<ConnectionPool>(
      [url = url_, settings] { return std::make_unique<Connection>(url, settings); }, options.max_connections,
      options.timeout, std::move(first), "postgresql");
}

PostgresRepository::~PostgresRepository() = default;

std::string PostgresRepository::url() const { return redact_url(url_); }

int PostgresRepository::open_connections() const { return pool_->open_connections(); }

int PostgresRepository::schema_version() {
  return with_connection("read the schema version",
                         [](Connection& connection) { return applied_schema_version(connection); });
}

void rethrow_with_context(const std::string& context) {
  try {
    throw;
  } catch (const StorageError& error) {
    throw StorageError(error.kind(), context + ": " + error.what());
  } catch (const std::exception& error) {
    if (is_connection_loss(error) || dynamic_cast<const pqxx::in_doubt_error*>(&error) != nullptr) throw;
    rethrow_as_storage_error(context);
  }
}

void require_step_fits_session(Transaction& transaction, const char* table, const char* what, Id session_id,
                               int expected_iteration, const NewTrial& trial) {
  const pqxx::result session = transaction.exec_params(
      std::string("SELECT iteration, axis_id FROM ") + table + " WHERE id = $1 FOR UPDATE", session_id);
  if (session.empty()) throw StorageError(StorageError::Kind::kConflict, missing_session_message(what, session_id));
  const std::int64_t iteration = int8(session[0][0]);
  const Id axis_id = int8(session[0][1]);
  if (iteration != expected_iteration) {  // another step got there first
    throw StorageError(StorageError::Kind::kConflict,
                       stale_iteration_message(what, session_id, iteration, expected_iteration));
  }
  FFTUNE_CHECK_ARG(trial.axis_id == axis_id, "trial.axis_id",
                   trial_on_other_axis_reason(trial.axis_id, what, session_id, axis_id));
}

bool update_session_status(Transaction& transaction, const char* table, Id session_id, const std::string& status,
                           const std::string& reason, const std::string& updated_at) {
  const pqxx::result updated = transaction.exec_params(
      std::string("UPDATE ") + table + " SET status = $1, status_reason = $2, updated_at = $3 WHERE id = $4",
      status, reason, updated_at, session_id);
  return updated.affected_rows() > 0;
}

}  // namespace fftune::storage::postgresql
