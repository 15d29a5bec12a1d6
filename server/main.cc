// fftuned: the fftune daemon. Subcommands: serve, migrate, token create|list|revoke, export, import, version
// (DESIGN.md "The command line").
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <thread>
#include <variant>

#include "server/api/api.h"
#include "server/app/heap_settings.h"
#include "server/app/parallel_for.h"
#include "server/app/stop_signals.h"
#include "server/auth/access.h"
#include "server/auth/token.h"
#include "server/http/http_server.h"
#include "server/io/history_commands.h"
#include "server/jobs/ff_jobs.h"
#include "server/jobs/ilc_jobs.h"
#include "server/jobs/job_runner.h"
#include "server/version.h"
#include "storage/clock.h"
#include "storage/repository.h"

namespace {

/// The storage URL the commands use by default: $FFTUNE_STORAGE, else sqlite:var/fftune.db
/// (relative to the working directory). The daemon and `fftuned token` find the same database
/// when both are started from the same directory or with the same FFTUNE_STORAGE.
std::string default_storage_url() {
  const char* env = std::getenv("FFTUNE_STORAGE");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("sqlite:var/fftune.db");
}

/// The storage as a message names it: an SQLite file by its absolute path, a PostgreSQL URL
/// without its password.
std::string storage_description(const std::string& url) {
  if (url.rfind("sqlite:", 0) == 0) {
    std::error_code ignored;
    return "sqlite:" + std::filesystem::absolute(url.substr(7), ignored).lexically_normal().string();
  }
  const std::size_t scheme = url.find("://"), at = url.find('@');
  if (scheme == std::string::npos || at == std::string::npos) return url;
  const std::size_t colon = url.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon + 1) + "***" + url.substr(at);
}

struct AuthOptions {
  std::string mode;               ///< "" (default: off on loopback, tokens elsewhere), off, on, tokens, proxy
  std::string proxy_user_header;  ///< proxy mode: the header naming the user
  std::string proxy_role = "write";
};

/// The authentication of `serve`, or an error message. Off is allowed on loopback only; a proxy
/// needs the header it sets.
std::variant<fftune::server::AuthConfig, std::string> auth_config(const AuthOptions& options, const std::string& listen) {
  using namespace fftune::server;
  AuthConfig config;
  if (options.mode.empty()) {
    config.mode = fftune::server::is_loopback_address(listen) ? AuthMode::kOff : AuthMode::kTokens;
  } else if (const auto mode = parse_auth_mode(options.mode)) {
    config.mode = *mode;
  } else {
    return "--auth " + options.mode + ": expected on, off or proxy";
  }
  if (config.mode == AuthMode::kOff && !fftune::server::is_loopback_address(listen)) {
    return "refusing to listen on " + listen +
           " without authentication: use --auth on (bearer tokens; fftuned token create), or --auth proxy --proxy-user-header NAME "
           "behind a reverse proxy that authenticates";
  }
  if (config.mode == AuthMode::kProxy) {
    if (options.proxy_user_header.empty()) return "--auth proxy needs --proxy-user-header NAME (the header the proxy sets to the user name)";
    config.proxy_user_header = options.proxy_user_header;
    std::transform(config.proxy_user_header.begin(), config.proxy_user_header.end(), config.proxy_user_header.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    const auto role = parse_role(options.proxy_role);
    if (!role) return "--proxy-role " + options.proxy_role + ": expected read, write or admin";
    config.proxy_role = *role;
  }
  return config;
}

/// The connection limits of `serve` (docs/reliability.md "Slow clients"), as the flags give them.
struct ConnectionOptions {
  int max_connections = 512;
  int max_connections_per_peer = 128;
  double header_timeout_s = 10;
  double body_timeout_s = 10;
  double min_body_rate_kib_s = 64;
  int keep_alive_s = 5;
};

/// Everything `fftuned serve` is started with, as its flags give it (main below, with the defaults
/// and ranges).
struct ServeOptions {
  std::string listen = "127.0.0.1";
  int port = 8080;
  std::string storage_url;
  int http_threads = 8;
  int workers = 1;
  int compute_threads = 0;
  double job_lease_s = 30;
  std::int64_t max_samples = 1'000'000;
  std::size_t max_body_mb = 256;
  std::string port_file;
  AuthOptions auth;
  ConnectionOptions connections;
  fftune::server::JobBudget job_budget;
};

int serve(const ServeOptions& o) {
  using namespace fftune;
  const std::string& listen = o.listen;
  const std::string& storage_url = o.storage_url;
  const int workers = o.workers;
  const AuthOptions& auth_options = o.auth;
  const ConnectionOptions& connections = o.connections;
  server::keep_large_buffers_in_the_heap();
  const auto auth = auth_config(auth_options, listen);
  if (const auto* error = std::get_if<std::string>(&auth)) {
    spdlog::error("{}", *error);
    return 2;
  }
  // SIGTERM and SIGINT in whatever thread they land (server/app/stop_signals.h); one thread
  // waits for them and stops the server.
  server::StopSignals stop_signals;

  std::unique_ptr<storage::Repository> repo = storage::open_repository(storage_url);
  server::App app{*repo, server::InputLimits{}, FFTUNE_VERSION_STRING, {}};
  app.limits.max_samples = o.max_samples;
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  server::JobRunner jobs(*repo, workers, std::string(host) + "/fftuned-" + std::to_string(getpid()),
                         std::chrono::milliseconds(static_cast<std::int64_t>(o.job_lease_s * 1000)), o.job_budget);
  server::register_ilc_jobs(jobs, app);
  server::register_ff_jobs(jobs, app);
  app.jobs = &jobs;
  app.compute_threads = o.compute_threads > 0 ? o.compute_threads : std::max(1, server::hardware_threads() / workers);
  const server::AccessGuard guard(*repo, std::get<server::AuthConfig>(auth));
  if (guard.mode() != server::AuthMode::kOff) app.access = &guard;
  server::Router router;
  server::register_all(router, app);
  router.set_guard([&guard](server::Request& request, const server::Route& route) { return guard.check(request, route); });
  server::HttpConfig config;
  config.listen_address = listen;
  config.port = o.port;
  config.threads = o.http_threads;
  config.max_body_bytes = o.max_body_mb << 20;
  config.max_connections = connections.max_connections;
  config.max_connections_per_peer = connections.max_connections_per_peer;
  config.keep_alive_s = connections.keep_alive_s;
  config.request_limits.header_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(connections.header_timeout_s * 1000));
  config.request_limits.body_grace = std::chrono::milliseconds(static_cast<std::int64_t>(connections.body_timeout_s * 1000));
  config.request_limits.min_body_bytes_per_s = connections.min_body_rate_kib_s * 1024.0;
  server::HttpServer http(router, config);
  const int bound = http.bind();
  jobs.start();
  spdlog::info("fftuned {} listening on http://{}:{} (storage {}, schema v{}, {} job worker(s), auth {})", FFTUNE_VERSION_STRING, listen, bound,
               storage_description(storage_url), repo->schema_version(), workers, auth_options.mode.empty() ? (guard.mode() == server::AuthMode::kOff ? "off" : "on") : auth_options.mode);
  if (!o.port_file.empty()) {
    if (FILE* f = std::fopen(o.port_file.c_str(), "w")) {
      std::fprintf(f, "%d\n", bound);
      std::fclose(f);
    }
  }
  std::thread waiter([&] {
    const int sig = stop_signals.wait();
    if (sig == 0) return;  // released: serve() returned by itself
    spdlog::info("received {}, finishing requests and stopping", sig == SIGTERM ? "SIGTERM" : "SIGINT");
    http.stop();
  });
  http.serve();
  // serve() returned: if it did so without a signal (bind lost), release the waiter.
  stop_signals.release();
  waiter.join();
  jobs.stop();   // running jobs stop at their next progress report and are re-queued
  repo.reset();  // closes the database cleanly
  spdlog::info("stopped");
  return 0;
}

int token_create(const std::string& storage_url, const std::string& user, const std::string& role_text, std::optional<int> valid_days) {
  using namespace fftune;
  const auto role = server::parse_role(role_text);
  if (!role) {
    spdlog::error("--role {}: expected read, write or admin", role_text);
    return 2;
  }
  auto repo = storage::open_repository(storage_url);
  const server::IssuedToken issued = server::issue_token(*repo, user, *role, valid_days, "cli");
  std::printf("token for user %s, role %s, key id %s, %s\n", issued.record.user.c_str(), issued.record.role.c_str(), issued.record.key_id.c_str(),
              issued.record.expires_at.empty() ? "valid until revoked" : ("expires " + issued.record.expires_at).c_str());
  std::printf("stored in %s (fftuned serve must use the same storage: --storage or FFTUNE_STORAGE)\n", storage_description(storage_url).c_str());
  std::printf("it is shown only now; keep it secret (send it as Authorization: Bearer <token>):\n%s\n", issued.token.c_str());
  return 0;
}

int token_list(const std::string& storage_url) {
  auto repo = fftune::storage::open_repository(storage_url);
  const std::string now = fftune::storage::system_clock_utc_iso8601();
  std::printf("%-12s  %-20s  %-5s  %-7s  %-24s  %s\n", "KEY ID", "USER", "ROLE", "STATUS", "CREATED", "EXPIRES");
  for (const auto& t : repo->list_tokens()) {
    const std::string status(fftune::server::token_status(t, now));
    std::printf("%-12s  %-20s  %-5s  %-7s  %-24s  %s\n", t.key_id.c_str(), t.user.c_str(), t.role.c_str(), status.c_str(), t.created_at.c_str(),
                t.expires_at.empty() ? "never" : t.expires_at.c_str());
  }
  return 0;
}

int token_revoke(const std::string& storage_url, const std::string& key_id) {
  auto repo = fftune::storage::open_repository(storage_url);
  if (!repo->revoke_token(key_id)) {
    spdlog::error("no token with key id {} (fftuned token list shows them)", key_id);
    return 1;
  }
  std::printf("token %s revoked\n", key_id.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"fftuned — feedforward autotuning daemon"};
  cli.require_subcommand(1);
  std::string storage_url = default_storage_url();

  auto* serve_cmd = cli.add_subcommand("serve", "serve the HTTP API and report pages");
  ServeOptions serve_options;
  std::string& listen = serve_options.listen;
  int& port = serve_options.port;
  int& http_threads = serve_options.http_threads;
  int& workers = serve_options.workers;
  double& job_lease_s = serve_options.job_lease_s;
  int& compute_threads = serve_options.compute_threads;
  std::int64_t& max_samples = serve_options.max_samples;
  std::size_t& max_body_mb = serve_options.max_body_mb;
  std::string& port_file = serve_options.port_file;
  serve_cmd->add_option("--listen", listen, "address to listen on")->capture_default_str();
  serve_cmd->add_option("--port", port, "port (0: any free port)")->capture_default_str()->check(CLI::Range(0, 65535));
  serve_cmd->add_option("--storage", storage_url, "storage URL: sqlite:PATH or postgresql://user@host:port/db (default: $FFTUNE_STORAGE, else sqlite:var/fftune.db)")->capture_default_str();
  serve_cmd->add_option("--http-threads", http_threads, "connection threads kept ready (more start on demand, up to --max-connections)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  ConnectionOptions& connections = serve_options.connections;
  serve_cmd->add_option("--max-connections", connections.max_connections, "connections served at once; further ones are answered 503 at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  serve_cmd->add_option("--max-connections-per-peer", connections.max_connections_per_peer,
                        "connections one client address may hold at once (0: no limit; behind a reverse proxy, 0)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  serve_cmd->add_option("--header-timeout-s", connections.header_timeout_s, "a request line and its headers must arrive within this, in all (else 408)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  serve_cmd->add_option("--body-timeout-s", connections.body_timeout_s,
                        "a body's grace: after it, the body must have arrived at --min-body-rate-kib-s on average (else 408)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  serve_cmd->add_option("--min-body-rate-kib-s", connections.min_body_rate_kib_s, "slowest average body upload rate accepted after the grace (KiB/s)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1e7));
  serve_cmd->add_option("--keep-alive-s", connections.keep_alive_s, "an idle connection waiting for its next request is closed after this")
      ->capture_default_str()
      ->check(CLI::Range(1, 3600));
  serve_cmd->add_option("--workers", workers, "job worker threads")->capture_default_str()->check(CLI::Range(1, 64));
  serve_cmd->add_option("--compute-threads", compute_threads, "threads one job may use (0: the cores shared out between the workers)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  serve_cmd->add_option("--job-lease-s", job_lease_s, "a running job's lease: another daemon retries it this long after its worker stops renewing")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  serve_cmd->add_option("--max-samples", max_samples, "longest signal accepted (samples per channel)")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{2}, std::int64_t{100'000'000}));
  serve_cmd->add_option("--max-body-mb", max_body_mb, "largest request body (MiB)")->capture_default_str()->check(CLI::Range(1, 4096));
  fftune::server::JobBudget& job_budget = serve_options.job_budget;
  std::size_t job_memory_mb = job_budget.max_bytes >> 20;
  serve_cmd->add_option("--job-memory-mb", job_memory_mb, "memory one job may need, as estimated from its params (MiB); larger jobs are refused with 422")
      ->capture_default_str()
      ->check(CLI::Range(16, 1 << 20));
  serve_cmd->add_option("--job-time-limit-s", job_budget.max_seconds, "run time one job may need, as estimated from its params (s); longer jobs are refused with 422")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e7));
  serve_cmd->add_option("--port-file", port_file, "write the bound port to this file (for scripts and tests)");
  AuthOptions& auth = serve_options.auth;
  serve_cmd->add_option("--auth", auth.mode, "on (bearer tokens), off (loopback only), proxy; default: off on loopback, on elsewhere");
  serve_cmd->add_option("--proxy-user-header", auth.proxy_user_header, "--auth proxy: the header the reverse proxy sets to the user name");
  serve_cmd->add_option("--proxy-role", auth.proxy_role, "--auth proxy: the role of every user the proxy names (read, write, admin)")
      ->capture_default_str();

  auto* migrate_cmd = cli.add_subcommand("migrate", "apply pending schema migrations and exit");
  migrate_cmd->add_option("--storage", storage_url, "storage URL: sqlite:PATH or postgresql://user@host:port/db (default: $FFTUNE_STORAGE, else sqlite:var/fftune.db)")->capture_default_str();
  auto* token_cmd = cli.add_subcommand("token", "manage bearer tokens (create prints the token once; the database keeps a salted hash)");
  token_cmd->require_subcommand(1);
  token_cmd->add_option("--storage", storage_url, "storage URL: sqlite:PATH or postgresql://… (default: $FFTUNE_STORAGE, else sqlite:var/fftune.db)")->capture_default_str();
  auto* token_create_cmd = token_cmd->add_subcommand("create", "issue a token for a user with a role");
  std::string token_user, token_role, token_key;
  std::optional<int> token_days;
  token_create_cmd->add_option("--user", token_user, "user name (letters, digits, . _ @ -)")->required();
  token_create_cmd->add_option("--role", token_role, "read | write | admin")->required();
  token_create_cmd->add_option("--valid-days", token_days, "expires after this many days (default: valid until revoked)")->check(CLI::Range(1, 36500));
  token_create_cmd->add_option("--storage", storage_url, "storage URL")->capture_default_str();
  auto* token_list_cmd = token_cmd->add_subcommand("list", "list tokens (key id, user, role, status)");
  token_list_cmd->add_option("--storage", storage_url, "storage URL")->capture_default_str();
  auto* token_revoke_cmd = token_cmd->add_subcommand("revoke", "revoke a token by its key id");
  token_revoke_cmd->add_option("key_id", token_key, "the key id (fftuned token list)")->required();
  token_revoke_cmd->add_option("--storage", storage_url, "storage URL")->capture_default_str();
  auto* export_cmd = cli.add_subcommand("export", "write an axis's whole history to a file (docs/export-format.md)");
  std::int64_t export_axis_id = 0;
  std::string export_output = "-";
  export_cmd->add_option("--storage", storage_url, "storage URL: sqlite:PATH or postgresql://… (default: $FFTUNE_STORAGE, else sqlite:var/fftune.db)")->capture_default_str();
  export_cmd->add_option("--axis", export_axis_id, "the axis's id")->required()->check(CLI::PositiveNumber);
  export_cmd->add_option("--output,-o", export_output, "the file to write (-: standard output)")->capture_default_str();
  auto* import_cmd = cli.add_subcommand("import", "import a history written by fftuned export, keeping its ids (one transaction)");
  std::string import_input;
  import_cmd->add_option("--storage", storage_url, "storage URL: sqlite:PATH or postgresql://… (default: $FFTUNE_STORAGE, else sqlite:var/fftune.db)")->capture_default_str();
  import_cmd->add_option("file", import_input, "the file to read (-: standard input)")->required();
  cli.add_subcommand("version", "print the version");

  CLI11_PARSE(cli, argc, argv);
  try {
    if (serve_cmd->parsed()) {
      job_budget.max_bytes = job_memory_mb << 20;
      serve_options.storage_url = storage_url;
      return serve(serve_options);
    }
    if (token_create_cmd->parsed()) return token_create(storage_url, token_user, token_role, token_days);
    if (token_list_cmd->parsed()) return token_list(storage_url);
    if (token_revoke_cmd->parsed()) return token_revoke(storage_url, token_key);
    if (export_cmd->parsed()) return fftune::server::export_history_command(storage_url, export_axis_id, export_output);
    if (import_cmd->parsed()) return fftune::server::import_history_command(storage_url, import_input);
    if (migrate_cmd->parsed()) {
      auto repo = fftune::storage::open_repository(storage_url);
      std::printf("schema version %d (%s)\n", repo->schema_version(), repo->backend().c_str());
      return 0;
    }
    std::printf("fftuned %s\n", FFTUNE_VERSION_STRING);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
