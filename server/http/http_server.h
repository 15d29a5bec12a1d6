#pragma once
/// @file
/// The HTTP transport: cpp-httplib behind this one interface. Every request is handed to the
/// Router; one log line per request (method, path, status, duration).
///
/// Every connection gets a thread of its own, started on demand (server/http/connection_limits.h),
/// and every request a total budget for its head and body (server/http/request_budget.h), so slow,
/// stalled and idle clients hold threads for bounded times without holding back anyone else
/// (docs/reliability.md "Slow clients"). Beyond the limits: 503 (too many connections, in all or
/// from one address), 408 (head or body too slow), 431 (headers too large), 414 (request line).

#include <cstddef>
#include <memory>
#include <string>

#include "server/http/request_budget.h"
#include "server/http/router.h"

namespace fftune::server {

struct HttpConfig {
  std::string listen_address = "127.0.0.1";
  int port = 8080;                       ///< 0: pick a free port
  int threads = 8;                        ///< connection threads kept ready; more start on demand
  int max_connections = 512;              ///< connections served at once; further ones get 503 at once
  int max_connections_per_peer = 128;     ///< connections one address may hold; 0: no limit; beyond: 503
  RequestLimits request_limits;           ///< head deadline, body rate, header sizes (408, 431)
  int keep_alive_s = 5;                   ///< a connection waiting for its next request is closed after this
  std::size_t max_body_bytes = 64u << 20;  ///< larger bodies get 413
  int read_timeout_s = 30;                ///< longest wait for any one read, whatever the budget allows
  int write_timeout_s = 30;               ///< longest wait for any one write (a client not reading)
};

class HttpServer {
 public:
  HttpServer(const Router& router, HttpConfig config);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds the socket. @return the bound port. @throws std::runtime_error if it cannot bind.
  int bind();
  /// Serves until stop(); returns after in-flight requests have completed.
  void serve();
  /// Asks serve() to return: stops accepting, lets running requests finish. Thread-safe,
  /// async-signal-unsafe (call from a normal thread).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fftune::server
