#include "server/http/http_server.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string_view>

#include "server/http/connection_limits.h"
#include "server/http/problem.h"
#include "server/http/utf8.h"

namespace fftune::server {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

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

/// A whole HTTP/1.1 response with a problem+json body, for answers written outside cpp-httplib
/// (connections refused before a request was read, requests cut off in their request line).
std::string raw_problem(int status, const std::string& detail, const std::string& extra_headers = "") {
  const Response p = problem(status, status_title(status), detail);
  return "HTTP/1.1 " + std::to_string(status) + " " + status_title(status) + "\r\nContent-Type: " + p.content_type +
         "\r\nContent-Length: " + std::to_string(p.body.size()) + "\r\nConnection: close\r\n" + extra_headers + "\r\n" + p.body;
}

/// The numeric address and port of a socket's peer (getpeername) or its own end (getsockname).
void socket_address(int fd, bool peer, std::string& ip, int& port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  const int rc = peer ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) : ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ip = "?";
  port = 0;
  if (rc != 0) return;
  char text[INET6_ADDRSTRLEN] = "";
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
    port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
    port = ntohs(a->sin6_port);
  }
  ip = text;
}

int poll_ms(Clock::duration d) {
  const auto ms = std::chrono::ceil<milliseconds>(d).count();
  return static_cast<int>(std::clamp<long long>(ms, 0, 200));  // short slices: stop() is noticed
}

/// Shuts the sending side, reads away what the client is still sending for up to 1 s (1 MiB),
/// then closes. Closing with unread bytes makes the kernel send a reset, which can destroy an
/// answer (408, 431, 503) before the client has read it; Apache and nginx linger the same way.
void linger_and_close(int fd) {
  ::shutdown(fd, SHUT_WR);
  const auto until = Clock::now() + std::chrono::seconds(1);
  std::size_t drained = 0;
  char buf[16384];
  while (drained < (1u << 20) && Clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n <= 0) break;
    drained += static_cast<std::size_t>(n);
  }
  ::close(fd);
}

std::string body_limit_detail(std::size_t limit) {
  return limit >= (std::size_t{1} << 20) ? fmt::format("the request body exceeds this endpoint's limit of {} MiB", limit >> 20)
                                          : fmt::format("the request body exceeds this endpoint's limit of {} KiB", limit >> 10);
}

/// What a breach of the request budget is answered with.
struct BreachAnswer {
  int status;
  std::string detail;
};

BreachAnswer breach_answer(const RequestBudget& budget) {
  const RequestLimits& l = budget.limits();
  const auto s = [](milliseconds ms) { return fmt::format("{:g} s", static_cast<double>(ms.count()) / 1000.0); };
  switch (budget.breach()) {
    case RequestBudget::Breach::kHeaderTimeout:
      return {408, "the request line and headers did not arrive within " + s(l.header_timeout) + " of their first byte (--header-timeout-s)"};
    case RequestBudget::Breach::kBodyTimeout:
      return {408, fmt::format("the body arrived too slowly: {} bytes after {} of grace and at less than {:g} KiB/s (--body-timeout-s, --min-body-rate-kib-s)",
                               budget.body_bytes(), s(l.body_grace), l.min_body_bytes_per_s / 1024.0)};
    case RequestBudget::Breach::kRequestLineTooLong:
      return {414, fmt::format("the request line is longer than {} bytes", l.max_header_bytes)};
    case RequestBudget::Breach::kHeadersTooLarge:
      return {431, fmt::format("request headers are limited to {} bytes per line and {} bytes in all", l.max_header_line_bytes, l.max_header_bytes)};
    case RequestBudget::Breach::kBodyTooLarge:
      return {413, body_limit_detail(budget.max_body_bytes())};
    case RequestBudget::Breach::kNone:
      break;
  }
  return {400, "Bad Request"};
}

/// cpp-httplib's own socket stream is internal to its library; this one reads through a request
/// budget. Reads wait at most until the budget's deadline (and read_timeout per read), writes
/// at most write_timeout per write. Buffered: the HTTP parser reads the head a byte at a time.
class BudgetStream final : public httplib::Stream {
 public:
  BudgetStream(int fd, RequestBudget& budget, const HttpConfig& config, std::function<bool()> stopping)
      : fd_(fd),
        budget_(budget),
        read_timeout_(std::chrono::seconds(config.read_timeout_s)),
        write_timeout_(std::chrono::seconds(config.write_timeout_s)),
        stopping_(std::move(stopping)) {}

  /// Waits up to `idle` for the next request's first byte (false: none came, or stop()).
  bool wait_for_request(Clock::duration idle) const {
    if (begin_ < end_) return true;
    const auto until = Clock::now() + idle;
    while (!stopping_()) {
      const auto left = until - Clock::now();
      if (left <= Clock::duration::zero()) return false;
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, poll_ms(left));
      if (r > 0) return true;  // a byte, or the client's close (the parser then reads EOF)
      if (r < 0 && errno != EINTR) return false;
    }
    return false;
  }
  /// A new request begins on this connection.
  void begin_request() { wrote_ = false; }
  /// Whether anything was written since begin_request().
  bool wrote() const { return wrote_; }

  bool is_readable() const override { return begin_ < end_ || wait_readable() > 0; }
  bool is_writable() const override {
    pollfd p{fd_, POLLOUT, 0};
    return ::poll(&p, 1, static_cast<int>(std::chrono::duration_cast<milliseconds>(write_timeout_).count())) > 0 && (p.revents & POLLOUT);
  }

  ssize_t read(char* ptr, size_t size) override {
    if (size == 0) return 0;
    if (begin_ == end_) {
      if (wait_readable() <= 0) return -1;
      const ssize_t n = recv_retrying(buffer_, sizeof buffer_);
      if (n <= 0) return n;  // 0: the client closed
      begin_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    const std::size_t k = std::min(size, end_ - begin_);
    if (!budget_.consume(buffer_ + begin_, k, Clock::now())) return -1;
    std::memcpy(ptr, buffer_ + begin_, k);
    begin_ += k;
    return static_cast<ssize_t>(k);
  }

  ssize_t write(const char* ptr, size_t size) override {
    wrote_ = true;
    if (!is_writable()) return -1;
    for (;;) {
      const ssize_t n = ::send(fd_, ptr, size, MSG_NOSIGNAL);
      if (n >= 0 || errno != EINTR) return n;
    }
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { socket_address(fd_, true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { socket_address(fd_, false, ip, port); }
  socket_t socket() const override { return fd_; }

 private:
  /// Waits for a readable socket until the budget's deadline or read_timeout, whichever comes
  /// first. 1: readable; 0: gave up (recorded in the budget as a timeout); −1: error.
  int wait_readable() const {
    const auto until = std::min(Clock::now() + read_timeout_, budget_.deadline());
    for (;;) {
      const auto left = until - Clock::now();
      // Reading a head stops at stop(); a body being uploaded may finish within its budget.
      if (left <= Clock::duration::zero() || (budget_.phase() == RequestBudget::Phase::kHead && stopping_())) {
        budget_.timed_out();
        return 0;
      }
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, poll_ms(left));
      if (r > 0) return 1;
      if (r < 0 && errno != EINTR) return -1;
    }
  }
  ssize_t recv_retrying(char* into, std::size_t n) const {
    for (;;) {
      const ssize_t got = ::recv(fd_, into, n, 0);
      if (got >= 0 || errno != EINTR) return got;
    }
  }

  const int fd_;
  RequestBudget& budget_;
  const Clock::duration read_timeout_;
  const Clock::duration write_timeout_;
  const std::function<bool()> stopping_;
  char buffer_[64 << 10];
  std::size_t begin_ = 0, end_ = 0;
  bool wrote_ = false;
};

/// The request budget of the connection this thread serves, for the error handler (which
/// cpp-httplib calls on the same thread, from inside process_request).
thread_local RequestBudget* t_budget = nullptr;

/// What was decided about the request this thread serves from its head alone, before any body
/// byte is read (admit_head): cpp-httplib's 100-continue and pre-routing handlers answer a
/// refusal from it, and handle() runs the admitted route with it.
struct HeadAdmission {
  bool decided = false;
  Request request;                  ///< without its body
  const Route* route = nullptr;     ///< the admitted route (null when refused)
  std::optional<Response> refusal;  ///< the answer instead of the route
  bool close = false;               ///< close the connection after answering (a body left unread)
};
thread_local HeadAdmission t_admission;

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return c >= '0' && c <= '9'; });
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

/// The framing of a request's body as its headers give it (RFC 9112 sec. 6), checked strictly:
/// one decimal Content-Length, or Transfer-Encoding: chunked alone; a request with neither has
/// no body. Returns the refusal for anything else (the body's end would be ambiguous: 400, and
/// the connection is closed).
std::optional<Response> check_framing(const httplib::Request& in, std::optional<std::uint64_t>& content_length, bool& chunked) {
  const auto lengths = in.headers.equal_range("Content-Length");
  const auto codings = in.headers.equal_range("Transfer-Encoding");
  const std::size_t n_lengths = static_cast<std::size_t>(std::distance(lengths.first, lengths.second));
  const std::size_t n_codings = static_cast<std::size_t>(std::distance(codings.first, codings.second));
  content_length.reset();
  chunked = false;
  if (n_lengths > 1) return problem(400, "Bad Request", "the request has more than one Content-Length header");
  if (n_lengths == 1 && n_codings > 0) return problem(400, "Bad Request", "the request has both Content-Length and Transfer-Encoding; send one");
  if (n_codings > 1) return problem(400, "Bad Request", "the request has more than one Transfer-Encoding header");
  if (n_codings == 1) {
    if (lower(trimmed(codings.first->second)) != "chunked") {
      return problem(501, "Not Implemented", "Transfer-Encoding " + codings.first->second.substr(0, 64) + " is not supported; send chunked or a Content-Length");
    }
    chunked = true;
    return std::nullopt;
  }
  if (n_lengths == 1) {
    const std::string value = trimmed(lengths.first->second);
    if (!all_digits(value) || value.size() > 18) {
      return problem(400, "Bad Request", "Content-Length must be a decimal number of bytes, not '" + value.substr(0, 40) + "'");
    }
    content_length = std::stoull(value);
  }
  return std::nullopt;
}

/// Header names a request may carry once only: two would make who is calling, or what the body
/// is, ambiguous.
bool single_valued(const std::string& lower_name) {
  return lower_name == "authorization" || lower_name == "content-type" || lower_name == "host";
}
/// Set on the accept thread while it closes a connection the pool had no room for.
thread_local bool t_pool_full = false;

/// Hands every connection to a ConnectionPool; one it has no room for is run at once on the
/// accept thread with t_pool_full set, and answered 503 without reading it.
class PoolTaskQueue final : public httplib::TaskQueue {
 public:
  PoolTaskQueue(std::size_t min_threads, std::size_t max_connections) : pool_(min_threads, max_connections) {}
  void enqueue(std::function<void()> fn) override {
    if (pool_.try_submit(fn)) return;
    t_pool_full = true;
    fn();
    t_pool_full = false;
  }
  void shutdown() override { pool_.shutdown(); }

 private:
  ConnectionPool pool_;
};

// The connection loop below replaces cpp-httplib internals as they are in 0.11.4 (Debian 12's
// libcpp-httplib-dev): the virtual process_and_close_socket and its use of svr_sock_, the Stream
// interface BudgetStream implements, process_request's pre-routing hook. `override` catches a
// changed signature, not a changed contract (what process_request expects of the stream, when it
// reads the body): another version must be read against these before it is built with.
static_assert(std::string_view(CPPHTTPLIB_VERSION) == "0.11.4",
              "server/http/http_server.cc overrides cpp-httplib 0.11.4 internals: review them against this version");

/// cpp-httplib's Server with its connection loop replaced (process_and_close_socket is its
/// designated virtual; SSLServer overrides it the same way): per-peer limit, request budgets,
/// keep-alive timeout, lingering close. Requests are still parsed and answered by
/// httplib::Server::process_request.
class GuardedServer final : public httplib::Server {
 public:
  /// `admit_head` decides on each request from its head (t_admission), before its body is read.
  GuardedServer(const HttpConfig& config, std::function<void(httplib::Request&)> admit_head)
      : config_(config), peers_(static_cast<std::size_t>(std::max(0, config.max_connections_per_peer))), admit_head_(std::move(admit_head)) {}

  /// cpp-httplib listens with a backlog of 5 (compiled into its library); a burst of
  /// connections would overflow it and wait for SYN retries (1 s, 3 s, …). listen() again on
  /// the bound socket sets the backlog anew.
  void widen_backlog(int backlog) {
    if (::listen(svr_sock_, backlog) != 0) spdlog::warn("cannot widen the listen backlog to {}: {}", backlog, std::strerror(errno));
  }

 private:
  bool stopping() const { return svr_sock_ == INVALID_SOCKET; }

  bool process_and_close_socket(socket_t sock) override {
    std::string peer;
    int peer_port = 0;
    socket_address(sock, true, peer, peer_port);
    if (t_pool_full) {
      // On the accept thread: answer without waiting (the answer fits the empty send buffer).
      const std::string answer = raw_problem(
          503, fmt::format("fftuned is serving its maximum of {} connections (--max-connections); retry later", config_.max_connections), "Retry-After: 1\r\n");
      ::send(sock, answer.data(), answer.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      ::close(sock);
      spdlog::warn("{}:{} refused: {} connections open (--max-connections)", peer, peer_port, config_.max_connections);
      return false;
    }
    std::optional<PeerConnections::Lease> lease = peers_.try_acquire(peer);
    if (!lease) {
      const std::string answer = raw_problem(503,
                                             fmt::format("the address {} holds {} connections already, the most one address may "
                                                         "(--max-connections-per-peer); close idle ones or retry later",
                                                         peer, peers_.limit()),
                                             "Retry-After: 1\r\n");
      ::send(sock, answer.data(), answer.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      linger_and_close(sock);
      spdlog::warn("{}:{} refused: the address holds {} connections (--max-connections-per-peer)", peer, peer_port, peers_.limit());
      return false;
    }
    // cpp-httplib writes a response's head and body with separate sends; with Nagle's algorithm
    // the body then waits for the ACK of the head, which a keep-alive client delays by up to
    // 40 ms (measured: GET /health p50 52 ms on reused connections before this).
    const int one = 1;
    ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    RequestBudget budget(config_.request_limits);
    BudgetStream stream(sock, budget, config_, [this] { return stopping(); });
    t_budget = &budget;
    bool ok = false;
    const auto keep_alive = std::chrono::seconds(std::max(0, config_.keep_alive_s));
    for (std::size_t left = keep_alive_max_count_; left > 0 && !stopping(); --left) {
      if (!stream.wait_for_request(keep_alive)) break;
      budget.start(Clock::now());
      stream.begin_request();
      t_admission = HeadAdmission{};
      bool connection_closed = false;
      ok = process_request(stream, left == 1, connection_closed, admit_head_);
      const bool refused_unread = t_admission.close;
      t_admission = HeadAdmission{};
      if (budget.breach() != RequestBudget::Breach::kNone) {
        const BreachAnswer answer = breach_answer(budget);
        // Cut off in the request line, cpp-httplib gives up without answering; answer here.
        if (!stream.wrote()) {
          const std::string raw = raw_problem(answer.status, answer.detail);
          stream.write(raw.data(), raw.size());
        }
        spdlog::info("{}:{} cut off after {} header and {} body bytes: {} ({})", peer, peer_port, budget.head_bytes(), budget.body_bytes(),
                     answer.detail, answer.status);
        ok = false;
        break;
      }
      if (!ok || connection_closed || refused_unread) break;
    }
    t_budget = nullptr;
    linger_and_close(sock);
    return ok;
  }

  const HttpConfig& config_;
  PeerConnections peers_;
  const std::function<void(httplib::Request&)> admit_head_;
};

}  // namespace

struct HttpServer::Impl {
  const Router& router;
  HttpConfig config;
  GuardedServer server;
  int port = 0;

  Impl(const Router& r, HttpConfig c) : router(r), config(std::move(c)), server(config, [this](httplib::Request& in) { admit_head(in); }) {}

  /// Decides on a request from its head alone (cpp-httplib calls it after reading the headers
  /// and before any body byte or a 100 Continue): strict framing, then the router's admission
  /// (canonical path, route, authentication and role), then the route's body limit. A refusal
  /// is answered without reading the body, and the connection then closes. Range headers are
  /// ignored (RFC 9110 sec. 14.2 allows it; answers are small or generated).
  void admit_head(httplib::Request& in) {
    HeadAdmission& a = t_admission;
    a = HeadAdmission{};
    a.decided = true;
    in.ranges.clear();
    std::optional<std::uint64_t> content_length;
    bool chunked = false;
    const bool has_body_bytes = [&] {
      const auto framing = check_framing(in, content_length, chunked);
      if (framing) a.refusal = *framing;
      return framing.has_value() || chunked || (content_length && *content_length > 0);
    }();
    if (!a.refusal && !content_length && !chunked) {
      // RFC 9112 sec. 6.3: a request with neither has an empty body; cpp-httplib would read to
      // the end of the connection (curl -X POST without -d waited for its 408).
      in.headers.emplace("Content-Length", "0");
    }
    Request& request = a.request;
    request.method = in.method;
    request.path = in.path;
    request.raw_path = in.target.substr(0, in.target.find_first_of("?#"));
    for (const auto& [k, v] : in.params) request.query.emplace(k, v);
    for (const auto& [k, v] : in.headers) {
      const std::string key = lower(k);
      if (key == "remote_addr" || key == "remote_port" || key == "local_addr" || key == "local_port") continue;  // cpp-httplib's own
      auto [it, inserted] = request.headers.emplace(key, v);
      if (inserted) continue;
      if (single_valued(key) && !a.refusal) a.refusal = problem(400, "Bad Request", "the request has more than one " + k + " header");
      it->second += (key == "cookie" ? "; " : ", ") + v;
    }
    if (!a.refusal) {
      if ((in.method == "GET" || in.method == "HEAD" || in.method == "OPTIONS") && has_body_bytes) {
        a.refusal = problem(400, "Bad Request", in.method + " requests carry no body here; send none (or use POST)");
      }
    }
    if (!a.refusal) {
      Admission admission = router.admit(request);
      if (admission.refusal) {
        a.refusal = std::move(admission.refusal);
      } else {
        a.route = admission.route;
        const std::size_t limit = a.route->body == BodyLimit::kSignals ? config.max_body_bytes : std::min(config.max_body_bytes, kSmallBodyBytes);
        if (content_length && *content_length > limit) {
          a.refusal = problem(413, "Payload Too Large", body_limit_detail(limit));
          a.route = nullptr;
        } else {
          // curl -d sends its body as a form; only the login form is one. Elsewhere the body is
          // read as what the endpoint takes (JSON), on every endpoint alike, and cpp-httplib
          // neither parses it as a form nor caps it at its 8 KiB form limit.
          const auto type = in.headers.find("Content-Type");
          if (type != in.headers.end() && lower(type->second).find("application/x-www-form-urlencoded") != std::string::npos &&
              a.route->pattern != "/login" && a.route->pattern != "/logout") {
            type->second = "application/json";
            request.headers["content-type"] = "application/json";
          }
          if (t_budget != nullptr) t_budget->limit_body(limit);
          if (content_length) in.body.reserve(static_cast<std::size_t>(*content_length));
        }
      }
    }
    if (a.refusal) {
      a.close = has_body_bytes;
      if (a.close) {
        in.headers.erase("Connection");
        in.headers.emplace("Connection", "close");  // cpp-httplib then answers with Connection: close
      }
      spdlog::info("{} {} {} (refused before the body)", in.method, in.path, a.refusal->status);
    }
  }

  /// Writes a response of ours into cpp-httplib's. Text pages (HTML, CSV, plain text) that
  /// echo a client's bytes are sent as well-formed UTF-8 (ill-formed bytes become U+FFFD).
  static void write(const Response& response, httplib::Response& out) {
    out.status = response.status;
    for (const auto& [k, v] : response.headers) out.set_header(k, v);
    if (response.content_type.starts_with("text/")) {
      out.set_content(repaired_utf8(response.body), response.content_type);
    } else {
      out.set_content(response.body, response.content_type);
    }
  }

  void handle(const httplib::Request& in, httplib::Response& out) {
    const auto start = std::chrono::steady_clock::now();
    HeadAdmission& a = t_admission;
    Response response;
    if (!a.decided || a.route == nullptr) {
      // Not reached: every request passes admit_head, and a refusal is answered before routing.
      response = problem(500, "Internal Server Error", "the request was not admitted");
    } else {
      Request request = std::move(a.request);
      // The body cpp-httplib read is ours alone now (its Request is a local of process_request
      // and not read after the handler): move it rather than copy up to --max-body-mb.
      request.body = std::move(const_cast<httplib::Request&>(in).body);
      // cpp-httplib parses a form-encoded body into its parameters once it has read it; the
      // handlers read the form's fields as query values (the login form).
      if (in.params.size() != request.query.size()) {
        request.query.clear();
        for (const auto& [k, v] : in.params) request.query.emplace(k, v);
      }
      response = router.run(*a.route, std::move(request));
    }
    write(response, out);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    spdlog::info("{} {} {} {:.1f} ms", in.method, in.path, response.status, ms);
  }
};

HttpServer::HttpServer(const Router& router, HttpConfig config) : impl_(std::make_unique<Impl>(router, std::move(config))) {
  auto& s = impl_->server;
  const HttpConfig& c = impl_->config;
  if (c.max_connections < 1) throw std::invalid_argument("--max-connections must be ≥ 1, not " + std::to_string(c.max_connections));
  // RequestBudget checks its limits; fail here, at start-up, rather than on the first connection.
  RequestBudget check(c.request_limits);
  const auto max_connections = static_cast<std::size_t>(c.max_connections);
  const std::size_t ready = std::min(static_cast<std::size_t>(std::max(1, c.threads)), max_connections);
  s.new_task_queue = [ready, max_connections] { return new PoolTaskQueue(ready, max_connections); };
  s.set_payload_max_length(c.max_body_bytes);
  // A request refused from its head is answered before its body: with no 100 Continue, and
  // without routing (the body is never read).
  s.set_expect_100_continue_handler([](const httplib::Request&, httplib::Response& out) {
    if (!t_admission.refusal) return 100;
    Impl::write(*t_admission.refusal, out);
    return out.status;
  });
  s.set_pre_routing_handler([](const httplib::Request&, httplib::Response& out) {
    if (!t_admission.refusal) return httplib::Server::HandlerResponse::Unhandled;
    Impl::write(*t_admission.refusal, out);
    return httplib::Server::HandlerResponse::Handled;
  });
  s.set_read_timeout(c.read_timeout_s, 0);
  s.set_write_timeout(c.write_timeout_s, 0);
  s.set_keep_alive_max_count(100);
  s.set_keep_alive_timeout(c.keep_alive_s);  // announced in the Keep-Alive header
  auto handler = [this](const httplib::Request& in, httplib::Response& out) { impl_->handle(in, out); };
  s.Get(".*", handler);
  s.Post(".*", handler);
  s.Patch(".*", handler);
  s.Delete(".*", handler);
  s.Put(".*", handler);
  s.Options(".*", handler);
  // Errors produced by httplib itself (413 payload too large, 400 malformed request line, …)
  // get the same problem+json envelope; requests cut off by their budget get 408, 414 or 431
  // instead of httplib's plain 400.
  s.set_error_handler([](const httplib::Request& in, httplib::Response& out) {
    if (!out.body.empty()) return;
    std::string detail;
    if (t_budget != nullptr && t_budget->breach() != RequestBudget::Breach::kNone) {
      const BreachAnswer answer = breach_answer(*t_budget);
      out.status = answer.status;
      detail = answer.detail;
      out.set_header("Connection", "close");
    }
    const std::string title = status_title(out.status);
    if (detail.empty()) detail = title;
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
  const HttpConfig& c = impl_->config;
  if (c.port == 0) {
    impl_->port = s.bind_to_any_port(c.listen_address);
  } else {
    impl_->port = s.bind_to_port(c.listen_address, c.port) ? c.port : -1;
  }
  if (impl_->port <= 0) {
    throw std::runtime_error("cannot listen on " + c.listen_address + ":" + std::to_string(c.port));
  }
  s.widen_backlog(std::min(c.max_connections, 4096));
  // One descriptor per connection, plus the database's, the logs' and the .mat children's pipes.
  const rlim_t needed = static_cast<rlim_t>(c.max_connections) + 128;
  rlimit files{};
  if (getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < needed) {
    files.rlim_cur = std::min(needed, files.rlim_max);
    setrlimit(RLIMIT_NOFILE, &files);
    if (files.rlim_cur < needed) {
      spdlog::warn("only {} file descriptors (ulimit -n) for --max-connections {}: connections beyond about {} will wait", files.rlim_cur,
                   c.max_connections, files.rlim_cur > 128 ? files.rlim_cur - 128 : 0);
    }
  }
  return impl_->port;
}

void HttpServer::serve() { impl_->server.listen_after_bind(); }

void HttpServer::stop() { impl_->server.stop(); }

}  // namespace fftune::server
