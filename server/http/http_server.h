#pragma once
/// @file
/// The HTTP transport: cpp-httplib behind this one interface. Every request is handed to the
/// Router; one log line per request (method, path, status, duration).

#include <cstddef>
#include <memory>
#include <string>

#include "server/http/router.h"

namespace fftune::server {

struct HttpConfig {
  std::string listen_address = "127.0.0.1";
  int port = 8080;                       ///< 0: pick a free port
  int threads = 8;                       ///< request worker threads
  std::size_t max_body_bytes = 64u << 20;  ///< larger bodies get 413
  int read_timeout_s = 30;               ///< slow clients are cut off after this
  int write_timeout_s = 30;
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
