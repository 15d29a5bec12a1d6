// fftuned: the fftune daemon. Subcommands: serve, migrate, version (DESIGN.md "The command line").
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <thread>

#include "server/api/api.h"
#include "server/app/parallel_for.h"
#include "server/http/http_server.h"
#include "server/jobs/ff_jobs.h"
#include "server/jobs/ilc_jobs.h"
#include "server/jobs/job_runner.h"
#include "server/version.h"
#include "storage/repository.h"

namespace {

bool is_loopback(const std::string& address) {
  return address == "127.0.0.1" || address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

/// Long trials (10⁶ samples = 8 MB per channel) would otherwise be mmapped and unmapped per
/// buffer; on a virtual machine the page faults of fresh mappings cost more than the filtering
/// itself (docs/performance.md: a 10⁶-sample stable inversion 162 → 58 ms). Buffers up to 64 MiB
/// come from the heap and up to 128 MiB of freed heap stay mapped.
void keep_large_buffers_in_the_heap() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
}

int serve(const std::string& listen, int port, const std::string& storage_url, int http_threads, int workers, std::int64_t max_samples,
          std::size_t max_body_mb, const std::string& port_file) {
  using namespace fftune;
  keep_large_buffers_in_the_heap();
  if (!is_loopback(listen)) {
    spdlog::error("refusing to listen on {}: without authentication fftuned serves only loopback addresses", listen);
    return 2;
  }
  // Block the stop signals in every thread; one thread waits for them and stops the server.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  std::unique_ptr<storage::Repository> repo = storage::open_repository(storage_url);
  server::App app{*repo, server::InputLimits{}, FFTUNE_VERSION_STRING, {}};
  app.limits.max_samples = max_samples;
  server::JobRunner jobs(*repo, workers, "fftuned-" + std::to_string(getpid()));
  server::register_ilc_jobs(jobs, app);
  server::register_ff_jobs(jobs, app);
  app.jobs = &jobs;
  app.compute_threads = std::max(1, server::hardware_threads() / workers);
  server::Router router;
  server::register_all(router, app);
  server::HttpConfig config;
  config.listen_address = listen;
  config.port = port;
  config.threads = http_threads;
  config.max_body_bytes = max_body_mb << 20;
  server::HttpServer http(router, config);
  const int bound = http.bind();
  jobs.start();
  spdlog::info("fftuned {} listening on http://{}:{} (storage {}, schema v{}, {} job worker(s))", FFTUNE_VERSION_STRING, listen, bound,
               repo->backend(), repo->schema_version(), workers);
  if (!port_file.empty()) {
    if (FILE* f = std::fopen(port_file.c_str(), "w")) {
      std::fprintf(f, "%d\n", bound);
      std::fclose(f);
    }
  }
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    spdlog::info("received {}, finishing requests and stopping", sig == SIGTERM ? "SIGTERM" : "SIGINT");
    http.stop();
  });
  http.serve();
  // serve() returned: if it did so without a signal (bind lost), release the waiter.
  pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  jobs.stop();   // running jobs stop at their next progress report and are re-queued
  repo.reset();  // closes the database cleanly
  spdlog::info("stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"fftuned — feedforward autotuning daemon"};
  cli.require_subcommand(1);
  std::string storage_url = "sqlite:var/fftune.db";

  auto* serve_cmd = cli.add_subcommand("serve", "serve the HTTP API and report pages");
  std::string listen = "127.0.0.1";
  int port = 8080;
  int http_threads = 8;
  int workers = 1;
  std::int64_t max_samples = 1'000'000;
  std::size_t max_body_mb = 256;
  std::string port_file;
  serve_cmd->add_option("--listen", listen, "address to listen on")->capture_default_str();
  serve_cmd->add_option("--port", port, "port (0: any free port)")->capture_default_str()->check(CLI::Range(0, 65535));
  serve_cmd->add_option("--storage", storage_url, "storage URL: sqlite:PATH")->capture_default_str();
  serve_cmd->add_option("--http-threads", http_threads, "HTTP worker threads")->capture_default_str()->check(CLI::Range(1, 256));
  serve_cmd->add_option("--workers", workers, "job worker threads")->capture_default_str()->check(CLI::Range(1, 64));
  serve_cmd->add_option("--max-samples", max_samples, "longest signal accepted (samples per channel)")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{2}, std::int64_t{100'000'000}));
  serve_cmd->add_option("--max-body-mb", max_body_mb, "largest request body (MiB)")->capture_default_str()->check(CLI::Range(1, 4096));
  serve_cmd->add_option("--port-file", port_file, "write the bound port to this file (for scripts and tests)");

  auto* migrate_cmd = cli.add_subcommand("migrate", "apply pending schema migrations and exit");
  migrate_cmd->add_option("--storage", storage_url, "storage URL: sqlite:PATH")->capture_default_str();
  cli.add_subcommand("version", "print the version");

  CLI11_PARSE(cli, argc, argv);
  try {
    if (serve_cmd->parsed()) return serve(listen, port, storage_url, http_threads, workers, max_samples, max_body_mb, port_file);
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
