#pragma once
// Starts a real fftuned on loopback (random port, temporary SQLite database) for API tests and
// talks to it over HTTP.
#include <gtest/gtest.h>
#include <httplib.h>

#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>

namespace fftune::server {
class JobRunner;
class Router;
}  // namespace fftune::server

namespace fftune::testing {

using Json = nlohmann::json;

/// One running daemon. Started in the constructor, stopped with SIGTERM in the destructor.
class Daemon {
 public:
  /// @param extra_args appended to "fftuned serve …"; with a --storage of its own it replaces the
  ///        default SQLite file in database_dir.
  explicit Daemon(const std::string& extra_args = "", const std::string& database_dir = "");
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  int port() const { return port_; }
  const std::string& database_path() const { return db_path_; }
  std::string url(const std::string& path) const { return "http://127.0.0.1:" + std::to_string(port_) + path; }
  /// Sends SIGTERM and waits; returns the exit status (as from waitpid).
  int stop();
  /// SIGKILL, no chance to clean up (a crash or a power cut as the database sees it); waits.
  void kill_hard();
  bool running() const { return pid_ > 0; }
  /// The daemon's process id (−1 once stopped).
  int pid() const { return pid_; }
  /// The daemon's combined stdout/stderr so far.
  std::string log() const;

  /// A GET. A job it fetches (GET /api/v1/jobs/{id}) is checked with check_job().
  httplib::Result get(const std::string& path, const httplib::Headers& headers = {}) const;
  httplib::Result post_json(const std::string& path, const Json& body) const;
  httplib::Result post(const std::string& path, const std::string& body, const std::string& content_type) const;
  httplib::Result patch_json(const std::string& path, const Json& body) const;
  httplib::Result del(const std::string& path) const;

  /// Submits a job (expecting 202) and waits up to 60 s for its terminal state; the job as the
  /// API answers it ({} if it was refused, the test failing).
  Json run_job(const std::string& kind, const Json& params) const;
  /// As run_job, expecting it to succeed.
  Json succeeded_job(const std::string& kind, const Json& params) const;

  /// Checks a job as the API answers it against its kind's schemas (GET /api/v1/jobs/kinds,
  /// the ones the OpenAPI document is built from): a succeeded job's result against the kind's
  /// result_schema, its signal names against the kind's x-signals; fails the test naming each
  /// difference. get() runs it on every job it fetches and stop() on every succeeded job the
  /// daemon stored, so every API test checks the schemas against the results it produces.
  void check_job(const Json& job, const httplib::Headers& headers = {}) const;

 private:
  void check_stored_jobs() const;
  std::string dir_;
  std::string db_path_;
  std::string log_path_;
  int pid_ = -1;
  int port_ = 0;
  bool own_dir_ = true;
  mutable std::mutex checks_mutex_;
  mutable Json kinds_;                        // guarded by checks_mutex_: GET /api/v1/jobs/kinds by name
  mutable std::set<std::int64_t> checked_;    // guarded by checks_mutex_: succeeded jobs already checked
};

/// Runs a shell command (stderr folded into stdout): its exit status (−1 if it did not exit) and output.
std::pair<int, std::string> run_command(const std::string& command);
/// `fftuned token create --user USER --role ROLE --storage STORAGE` (expecting it to succeed):
/// the token it prints.
std::string create_token(const std::string& storage, const std::string& user, const std::string& role);
/// The last line of a command's output, trailing newlines dropped (a token `fftuned token create` printed).
std::string last_line(std::string text);

/// The entities mstch writes (&amp; &lt; &gt; &quot; &#39; &#x2F;) decoded.
std::string html_unescape(std::string s);

/// PRAGMA integrity_check on an SQLite file no daemon has open: "ok", or what SQLite reports.
std::string sqlite_integrity_check(const std::string& db_path);

/// Every row of every table of an SQLite file, in rowid order, as one text: equal before and
/// after a request exactly when it wrote nothing. Read-only (the daemon may keep it open).
std::string sqlite_contents(const std::string& db_path);

/// A process's resident set (VmRSS) or its peak (VmHWM) in MiB, from /proc (−1 if unreadable).
double rss_mib(int pid, bool peak = false);
/// Starts a new peak-RSS count for the process (echo 5 > /proc/PID/clear_refs).
void reset_peak_rss(int pid);

/// Runs `read` on what the daemon registers, as main() does (every job kind, every route), in
/// process on a throwaway SQLite database: for the tests that check the registrations.
void with_registrations(const std::function<void(const server::JobRunner& jobs, const server::Router& router)>& read);

/// Parses a response body as JSON (fails the test on error).
Json body_json(const httplib::Result& r);

/// A 200 with Content-Type image/png and a PNG signature.
::testing::AssertionResult is_png(const httplib::Result& r);
/// Expects a problem+json error with that status (and field, if given).
::testing::AssertionResult is_problem(const httplib::Result& r, int status, const std::string& field = "");

}  // namespace fftune::testing
