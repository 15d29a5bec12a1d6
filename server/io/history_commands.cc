#include "server/io/history_commands.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "server/io/history_archive.h"
#include "server/io/history_validation.h"
#include "server/version.h"
#include "storage/clock.h"

namespace fftune::server {

namespace {

// Messages go to standard error: standard output may be the archive itself.
void log_to_stderr() {
  static const bool done = [] {
    spdlog::set_default_logger(spdlog::stderr_color_mt("fftuned"));
    return true;
  }();
  (void)done;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string count(const storage::ImportCount& c, const char* what) {
  return std::to_string(c.inserted + c.skipped) + " " + what + " (" + std::to_string(c.inserted) + " new, " +
         std::to_string(c.skipped) + " already there)";
}

}  // namespace

int export_history_command(const std::string& storage_url, storage::Id axis_id, const std::string& output) {
  log_to_stderr();
  if (output == "-" && isatty(STDOUT_FILENO)) {
    spdlog::error("export: standard output is a terminal; redirect it to a file (> axis.tar.gz) or use --output FILE");
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  auto repo = storage::open_repository(storage_url);
  std::optional<storage::AxisHistory> history = repo->export_axis(axis_id);
  if (!history) {
    spdlog::error("export: there is no axis {} in the storage ({} backend)", axis_id, repo->backend());
    return 1;
  }
  const std::vector<storage::Id> missing = add_references_named_in_documents(*repo, *history);
  for (const storage::Id id : missing) {
    spdlog::warn("export: a document of the history names reference {}, which does not exist; not exported", id);
  }
  for (const storage::DetachedLink& link : history->detached_links) {
    spdlog::warn("export: {} {}: {} {} is outside axis {}'s history; exported as null", link.record, link.id,
                 link.field, link.target_id, axis_id);
  }
  const double read_s = seconds_since(start);
  HistoryArchiveHeader header;
  header.fftune_version = FFTUNE_VERSION_STRING;
  header.schema_version = repo->schema_version();
  header.source_backend = repo->backend();
  header.exported_at = storage::system_clock_utc_iso8601();
  const HistoryArchiveStats stats = write_history_archive(output, *history, header);
  std::size_t evaluations = 0;
  for (const auto& controller : history->controllers) evaluations += controller.evaluations.size();
  std::fprintf(stderr,
               "exported axis %lld \"%s\": %zu references, %zu trials, %zu ILC sessions, %zu jobs, %zu controllers "
               "(%zu evaluations), %zu tuning sessions; %lld signals, %lld bytes uncompressed; read %.3f s, "
               "total %.3f s\n",
               static_cast<long long>(axis_id), history->axis.name.c_str(), history->references.size(),
               history->trials.size(), history->ilc_sessions.size(), history->jobs.size(),
               history->controllers.size(), evaluations, history->tuning_sessions.size(),
               static_cast<long long>(stats.signals), static_cast<long long>(stats.signal_bytes), read_s,
               seconds_since(start));
  return 0;
}

int import_history_command(const std::string& storage_url, const std::string& input) {
  log_to_stderr();
  if (input == "-" && isatty(STDIN_FILENO)) {
    spdlog::error("import: standard input is a terminal; give the file (fftuned import FILE) or redirect it");
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  HistoryArchive archive;
  try {
    archive = read_history_archive(input);
  } catch (const HistoryArchiveError& error) {
    spdlog::error("import: {}; nothing was imported", error.what());
    return 1;
  }
  try {
    validate_history_records(archive.history, InputLimits{});
  } catch (const HistoryArchiveError& error) {
    spdlog::error("import: {}", error.what());
    return 1;
  }
  const double read_s = seconds_since(start);
  auto repo = storage::open_repository(storage_url);
  storage::ImportOutcome outcome;
  try {
    outcome = repo->import_history(archive.history);
  } catch (const std::invalid_argument& error) {  // fftune::InvalidArgument: the history is inconsistent
    spdlog::error("import: {}: the history in the file is inconsistent: {}; nothing was imported",
                  input == "-" ? std::string("standard input") : input, error.what());
    return 1;
  } catch (const storage::StorageError& error) {  // a conflict with the target, or the target failed
    spdlog::error("import: {}", error.what());
    return 1;
  }
  std::fprintf(stderr,
               "imported axis %lld \"%s\" (exported %s by fftune %s from %s, schema %d): %s, %s, %s, %s, %s, %s, %s, "
               "%s; read %.3f s, total %.3f s\n",
               static_cast<long long>(archive.history.axis.id), archive.history.axis.name.c_str(),
               archive.header.exported_at.c_str(), archive.header.fftune_version.c_str(),
               archive.header.source_backend.c_str(), archive.header.schema_version,
               count(outcome.axes, "axis").c_str(), count(outcome.references, "references").c_str(),
               count(outcome.trials, "trials").c_str(), count(outcome.ilc_sessions, "ILC sessions").c_str(),
               count(outcome.jobs, "jobs").c_str(), count(outcome.controllers, "controllers").c_str(),
               count(outcome.controller_evaluations, "evaluations").c_str(),
               count(outcome.tuning_sessions, "tuning sessions").c_str(), read_s, seconds_since(start));
  return 0;
}

}  // namespace fftune::server
