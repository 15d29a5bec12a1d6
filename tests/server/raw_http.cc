#include "tests/server/raw_http.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>

namespace fftune::testing {

int connect_from(int port, const std::string& source) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in from{};
  from.sin_family = AF_INET;
  inet_pton(AF_INET, source.c_str(), &from.sin_addr);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool send_all(int fd, const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

std::pair<std::string, bool> read_until_closed(int fd, double timeout_s) {
  using Clock = std::chrono::steady_clock;
  std::string got;
  const auto start = Clock::now();
  while (std::chrono::duration<double>(Clock::now() - start).count() < timeout_s) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n == 0 || (n < 0 && errno == ECONNRESET)) return {got, true};
    if (n < 0) continue;
    got.append(buf, static_cast<std::size_t>(n));
  }
  return {got, false};
}

RawResponse parse_raw_response(const std::string& bytes) {
  RawResponse r;
  r.raw = bytes;
  const std::size_t head_end = bytes.find("\r\n\r\n");
  const std::string head = bytes.substr(0, head_end);
  if (head.rfind("HTTP/1.", 0) != 0 || head.size() < 12) return r;
  r.status = std::atoi(head.substr(9, 3).c_str());
  std::size_t pos = head.find("\r\n");
  while (pos != std::string::npos && pos + 2 < head.size()) {
    const std::size_t end = head.find("\r\n", pos + 2);
    const std::string line = head.substr(pos + 2, end == std::string::npos ? std::string::npos : end - pos - 2);
    const std::size_t colon = line.find(':');
    if (colon != std::string::npos) {
      std::string name = line.substr(0, colon);
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      std::size_t v = colon + 1;
      while (v < line.size() && line[v] == ' ') ++v;
      r.headers.emplace(name, line.substr(v));
    }
    pos = end;
  }
  if (head_end != std::string::npos) r.body = bytes.substr(head_end + 4);
  return r;
}

RawResponse raw_exchange(int port, const std::string& request, double timeout_s) {
  const int fd = connect_from(port);
  if (fd < 0) return {};
  send_all(fd, request);
  auto [bytes, closed] = read_until_closed(fd, timeout_s);
  ::close(fd);
  RawResponse r = parse_raw_response(bytes);
  r.closed = closed;
  return r;
}

}  // namespace fftune::testing
