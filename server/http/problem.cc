#include "server/http/problem.h"

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "storage/repository.h"

namespace fftune::server {

namespace {

/// `text` cut to at most kMaxProblemText bytes, at a UTF-8 character boundary, marked with "…".
std::string bounded(const std::string& text) {
  if (text.size() <= kMaxProblemText) return text;
  std::size_t cut = kMaxProblemText;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut) + "…";
}

}  // namespace

Response problem(int status, const std::string& title, const std::string& detail, const std::string& field) {
  nlohmann::json j = {{"type", "about:blank"}, {"title", title}, {"status", status}, {"detail", bounded(detail)}};
  if (!field.empty()) j["field"] = bounded(field);
  Response r = Response::json(status, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  r.content_type = "application/problem+json";
  return r;
}

Response problem_from_current_exception(void (*log_internal)(const std::string&)) {
  try {
    throw;
  } catch (const ApiError& e) {
    return problem(e.status(), e.title(), e.detail(), e.field());
  } catch (const InvalidArgument& e) {
    return problem(400, "Bad Request", e.reason(), e.field());
  } catch (const nlohmann::json::parse_error& e) {
    return problem(400, "Bad Request", std::string("malformed JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {
    return problem(400, "Bad Request", std::string("invalid JSON value: ") + e.what());
  } catch (const storage::StorageError& e) {
    using Kind = storage::StorageError::Kind;
    switch (e.kind()) {
      case Kind::kUnavailable:
        log_internal(e.what());
        return problem(503, "Service Unavailable", "the database is unavailable; retry later");
      case Kind::kConflict:
        return problem(409, "Conflict", e.what());
      case Kind::kFull:
        log_internal(e.what());
        return problem(507, "Insufficient Storage", "the database is full; nothing was stored");
      case Kind::kCorrupt:
      case Kind::kInternal:
        log_internal(e.what());
        return problem(500, "Internal Server Error", "a storage error occurred; nothing was stored");
    }
  } catch (const NumericalFailure& e) {
    return problem(422, "Unprocessable Entity", std::string("numerical failure: ") + e.what());
  } catch (const std::bad_alloc&) {
    log_internal("out of memory");
    return problem(507, "Insufficient Storage", "the request needs more memory than is available");
  } catch (const std::exception& e) {
    log_internal(e.what());
  } catch (...) {
    log_internal("unknown exception");
  }
  return problem(500, "Internal Server Error", "an internal error occurred");
}

}  // namespace fftune::server
