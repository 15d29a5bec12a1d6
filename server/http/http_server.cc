#include "server/http/http_server.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <stdexcept>

#include "server/http/problem.h"

namespace fftune::server {
namespace {

std::string status_title(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 413: return "Payload Too Large";
    case 414: return "URI Too Long";
    case 415: return "Unsupported Media Type";
    case 416: return "Range Not Satisfiable";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return status >= 500 ? "Server Error" : "Client Error";
  }
}

}  // namespace

struct HttpServer::Impl {
  const Router& router;
  HttpConfig config;
  httplib::Server server;
  int port = 0;

  Impl(const Router& r, HttpConfig c) : router(r), config(std::move(c)) {}

  void handle(const httplib::Request& in, httplib::Response& out) {
    const auto start = std::chrono::steady_clock::now();
    Request request;
    request.method = in.method;
    request.path = in.path;
    for (const auto& [k, v] : in.params) request.query.emplace(k, v);
    for (const auto& [k, v] : in.headers) {
      std::string key = k;
      std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return std::tolower(c); });
      request.headers[key] = v;
    }
    request.body = in.body;
    const Response response = router.dispatch(std::move(request));
    out.status = response.status;
    for (const auto& [k, v] : response.headers) out.set_header(k, v);
    out.set_content(response.body, response.content_type);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    spdlog::info("{} {} {} {:.1f} ms", in.method, in.path, response.status, ms);
  }
};

HttpServer::HttpServer(const Router& router, HttpConfig config) : impl_(std::make_unique<Impl>(router, std::move(config))) {
  auto& s = impl_->server;
  const int threads = std::max(1, impl_->config.threads);
  s.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  s.set_payload_max_length(impl_->config.max_body_bytes);
  s.set_read_timeout(impl_->config.read_timeout_s, 0);
  s.set_write_timeout(impl_->config.write_timeout_s, 0);
  s.set_keep_alive_max_count(100);
  auto handler = [this](const httplib::Request& in, httplib::Response& out) { impl_->handle(in, out); };
  s.Get(".*", handler);
  s.Post(".*", handler);
  s.Patch(".*", handler);
  s.Delete(".*", handler);
  s.Put(".*", handler);
  s.Options(".*", handler);
  // Errors produced by httplib itself (413 payload too large, 400 malformed request line, …)
  // get the same problem+json envelope.
  s.set_error_handler([](const httplib::Request& in, httplib::Response& out) {
    if (!out.body.empty()) return;
    const std::string title = status_title(out.status);
    std::string detail = title;
    if (out.status == 400 && (in.method == "POST" || in.method == "PATCH") && !in.has_header("Content-Length") &&
        !in.has_header("Transfer-Encoding")) {
      detail = "a " + in.method + " needs a body with a Content-Length (send {} for none, e.g. curl -d '{}')";
    }
    if (out.status == 413) {
      // cpp-httplib caps form-encoded bodies (curl -d without a Content-Type) at 8 KiB whatever
      // the configured limit; JSON and CSV bodies get the configured limit.
      const std::string type = in.get_header_value("Content-Type");
      detail = type.find("application/x-www-form-urlencoded") != std::string::npos
                   ? "form-encoded bodies are limited to 8 KiB; send JSON with -H 'Content-Type: application/json' (or CSV as text/csv)"
                   : "the request body exceeds the configured limit (--max-body-mb)";
    }
    const Response p = problem(out.status, title, detail);
    out.set_content(p.body, p.content_type);
    spdlog::info("{} {} {} (rejected by the transport)", in.method, in.path, out.status);
  });
}

HttpServer::~HttpServer() = default;

int HttpServer::bind() {
  auto& s = impl_->server;
  if (impl_->config.port == 0) {
    impl_->port = s.bind_to_any_port(impl_->config.listen_address);
  } else {
    impl_->port = s.bind_to_port(impl_->config.listen_address, impl_->config.port) ? impl_->config.port : -1;
  }
  if (impl_->port <= 0) {
    throw std::runtime_error("cannot listen on " + impl_->config.listen_address + ":" + std::to_string(impl_->config.port));
  }
  return impl_->port;
}

void HttpServer::serve() { impl_->server.listen_after_bind(); }

void HttpServer::stop() { impl_->server.stop(); }

}  // namespace fftune::server
