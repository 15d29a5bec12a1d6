// Slow and stalling clients against a real fftuned (docs/reliability.md "Slow clients"): many
// connections that stall after a partial request line, trickle header bytes (slowloris), stall
// in the body or idle on keep-alive must neither starve other requests nor outlive the daemon's
// deadlines; one peer cannot take every connection; oversized headers are answered 431.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/daemon_fixture.h"
#include "tests/server/raw_http.h"

namespace fftune::testing {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// One kind of misbehaving connection: how it was opened and by when the daemon must close it.
struct Stall {
  std::string kind;
  int fd = -1;
  Clock::time_point stalled_at;  ///< when the client stopped making progress
  double close_within_s = 0;     ///< the daemon's deadline for it, plus slack for a loaded machine
  std::string expect_prefix;     ///< what the daemon answers before closing ("" = nothing needed)
  double closed_after_s = -1;    ///< measured
  std::string answer;
};

Stall stall(const std::string& kind, int fd, double close_within_s, const std::string& expect_prefix) {
  Stall s;
  s.kind = kind;
  s.fd = fd;
  s.close_within_s = close_within_s;
  s.expect_prefix = expect_prefix;
  return s;
}

// The daemon's defaults (docs/api.md "serve"): headers within 10 s, a body's first 10 s free of
// any rate, keep-alive connections idle for at most 5 s. 3 s slack: a loaded 2-core machine.
constexpr double kHeaderTimeoutS = 10, kBodyGraceS = 10, kKeepAliveS = 5, kSlackS = 3;

class SlowClients : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon();
    axis_id_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Daemon* daemon_;
  static int axis_id_;
  const Daemon& d() const { return *daemon_; }

  /// A GET and a small CSV trial upload from 127.0.0.1 on fresh connections; each must be
  /// answered (200 / 201) within `bound_s`. Records the slower of the two in `worst_s`.
  void expect_prompt_answers(double bound_s, double& worst_s) const {
    httplib::Client c("127.0.0.1", d().port());
    c.set_connection_timeout(static_cast<time_t>(bound_s) + 1, 0);
    c.set_read_timeout(static_cast<time_t>(bound_s) + 1, 0);
    c.set_keep_alive(false);
    auto t = Clock::now();
    const auto health = c.Get("/api/v1/health");
    const double health_s = seconds_since(t);
    ASSERT_TRUE(health) << "GET /api/v1/health failed after " << health_s << " s: " << httplib::to_string(health.error());
    EXPECT_EQ(health->status, 200);
    EXPECT_LT(health_s, bound_s) << "GET /api/v1/health took " << health_s << " s";
    std::string csv = "t,y,e,u_fb\n";
    for (int k = 0; k < 200; ++k) csv += std::to_string(k * 2e-4) + "," + std::to_string(1e-3 * k) + "," + std::to_string(1e-6 * (k % 5)) + ",0.25\n";
    t = Clock::now();
    const auto upload = c.Post(("/api/v1/axes/" + std::to_string(axis_id_) + "/trials").c_str(), csv, "text/csv");
    const double upload_s = seconds_since(t);
    ASSERT_TRUE(upload) << "the trial upload failed after " << upload_s << " s: " << httplib::to_string(upload.error());
    EXPECT_EQ(upload->status, 201) << upload->body;
    EXPECT_LT(upload_s, bound_s) << "the trial upload took " << upload_s << " s";
    worst_s = std::max({worst_s, health_s, upload_s});
  }
};
Daemon* SlowClients::daemon_ = nullptr;
int SlowClients::axis_id_ = 0;

// 64 connections of each kind, every kind from its own address (the per-peer limit is not
// what is tested here): requests from a fifth address are answered promptly all the while, and
// each stalled connection is closed by its deadline — with 408 where a request had begun.
TEST_F(SlowClients, StalledConnectionsOfEveryKindNeitherStarveRequestsNorOutliveTheirDeadlines) {
  constexpr int kPerKind = 64;
  std::vector<Stall> stalls;
  const std::string post_head = "POST /api/v1/axes/" + std::to_string(axis_id_) +
                                "/trials HTTP/1.1\r\nHost: x\r\nContent-Type: text/csv\r\nContent-Length: 100000\r\n\r\n";
  for (int i = 0; i < kPerKind; ++i) {
    // (a) a partial request line, then nothing
    Stall a = stall("partial request line", connect_from(d().port(), "127.0.0.2"), kHeaderTimeoutS + kSlackS, "HTTP/1.1 408");
    ASSERT_GE(a.fd, 0) << "connect: " << std::strerror(errno);
    ASSERT_TRUE(send_all(a.fd, "GET /api/v1/hea"));
    a.stalled_at = Clock::now();
    stalls.push_back(a);
    // (b) slowloris: a request line and one header byte a second (sent by the trickler below)
    Stall b = stall("header byte a second", connect_from(d().port(), "127.0.0.3"), kHeaderTimeoutS + kSlackS, "HTTP/1.1 408");
    ASSERT_GE(b.fd, 0) << "connect: " << std::strerror(errno);
    ASSERT_TRUE(send_all(b.fd, "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n"));
    b.stalled_at = Clock::now();
    stalls.push_back(b);
    // (c) complete headers announcing 100 000 bytes, 16 of them sent
    Stall c = stall("stalled body", connect_from(d().port(), "127.0.0.4"), kBodyGraceS + kSlackS, "HTTP/1.1 408");
    ASSERT_GE(c.fd, 0) << "connect: " << std::strerror(errno);
    ASSERT_TRUE(send_all(c.fd, post_head + "t,y,e,u_fb\n0,0,"));
    c.stalled_at = Clock::now();
    stalls.push_back(c);
  }
  // (d) idle keep-alive connections: one answered request each, then silence
  for (int i = 0; i < kPerKind; ++i) {
    Stall k = stall("idle keep-alive", connect_from(d().port(), "127.0.0.5"), kKeepAliveS + kSlackS, "");
    ASSERT_GE(k.fd, 0) << "connect: " << std::strerror(errno);
    ASSERT_TRUE(send_all(k.fd, "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n"));
    std::string answer;
    const auto start = Clock::now();
    while (answer.find("\"status\"") == std::string::npos && seconds_since(start) < 10) {
      pollfd p{k.fd, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[2048];
      const ssize_t n = ::recv(k.fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      answer.append(buf, static_cast<std::size_t>(n));
    }
    k.stalled_at = Clock::now();
    if (answer.rfind("HTTP/1.1 200", 0) != 0) {
      // The old daemon (a fixed pool of 8 threads) is already saturated here.
      ADD_FAILURE() << "keep-alive connection " << i << " got no answer to its first request within 10 s";
      ::close(k.fd);
      break;
    }
    stalls.push_back(k);
  }
  std::atomic<bool> trickling{true};
  std::thread trickler([&] {
    while (trickling) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      for (const Stall& s : stalls) {
        if (s.kind == "header byte a second") ::send(s.fd, "X", 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      }
    }
  });

  // Requests from a host that behaves: answered promptly while every stalled connection is open.
  double worst_s = 0;
  for (int round = 0; round < 3; ++round) {
    expect_prompt_answers(5.0, worst_s);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  RecordProperty("worst_answer_s", std::to_string(worst_s));

  // Every stalled connection is closed by the daemon within its deadline.
  std::vector<pollfd> fds;
  for (const Stall& s : stalls) fds.push_back({s.fd, POLLIN, 0});
  std::size_t open = stalls.size();
  const auto wait_start = Clock::now();
  while (open > 0 && seconds_since(wait_start) < kHeaderTimeoutS + 2 * kSlackS + 2) {
    ::poll(fds.data(), fds.size(), 200);
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buf[4096];
      const ssize_t n = ::recv(fds[i].fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        stalls[i].answer.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      stalls[i].closed_after_s = std::chrono::duration<double>(Clock::now() - stalls[i].stalled_at).count();
      fds[i].fd = -1;
      --open;
    }
  }
  trickling = false;
  trickler.join();
  std::map<std::string, double> latest_close_s;  // per kind, for the record (docs/reliability.md)
  for (const Stall& s : stalls) latest_close_s[s.kind] = std::max(latest_close_s[s.kind], s.closed_after_s);
  for (const auto& [kind, seconds] : latest_close_s) RecordProperty("closed_within_s: " + kind, std::to_string(seconds));
  for (const Stall& s : stalls) {
    if (s.closed_after_s < 0) {
      ADD_FAILURE() << s.kind << ": still open " << seconds_since(s.stalled_at) << " s after it stalled (deadline " << s.close_within_s << " s)";
    } else {
      EXPECT_LE(s.closed_after_s, s.close_within_s) << s.kind;
      if (!s.expect_prefix.empty()) {
        EXPECT_EQ(s.answer.substr(0, s.expect_prefix.size()), s.expect_prefix) << s.kind << ": " << s.answer;
      }
    }
    ::close(s.fd);
  }
  double worst_after_s = 0;
  expect_prompt_answers(5.0, worst_after_s);  // and the daemon is alive
}

// One address may hold at most --max-connections-per-peer (default 128) connections at once:
// the next one is answered 503 at once, while other addresses are served as before.
TEST_F(SlowClients, OnePeerCannotHoldMoreThanItsShareOfConnections) {
  constexpr int kPerPeer = 128;
  std::vector<int> held;
  for (int i = 0; i < kPerPeer; ++i) {
    const int fd = connect_from(d().port(), "127.0.0.9");
    ASSERT_GE(fd, 0) << "connect: " << std::strerror(errno);
    ASSERT_TRUE(send_all(fd, "GET /api/v1/hea"));
    held.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // all of them accepted
  const int extra = connect_from(d().port(), "127.0.0.9");
  ASSERT_GE(extra, 0);
  send_all(extra, "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
  const auto start = Clock::now();
  const auto [answer, closed] = read_until_closed(extra, 5.0);
  EXPECT_TRUE(closed) << "connection " << kPerPeer + 1 << " from one address was not closed";
  EXPECT_LT(seconds_since(start), 2.0);
  EXPECT_EQ(answer.substr(0, 12), "HTTP/1.1 503") << answer;
  EXPECT_NE(answer.find("127.0.0.9"), std::string::npos) << "the 503 should name the address: " << answer;
  EXPECT_NE(answer.find("application/problem+json"), std::string::npos) << answer;
  ::close(extra);
  double worst_s = 0;
  expect_prompt_answers(5.0, worst_s);
  for (const int fd : held) ::close(fd);
}

// Headers beyond cpp-httplib's 8 KiB line limit or beyond fftuned's 64 KiB total: 431 with a
// problem+json body, and the connection closed; the daemon stays up.
TEST_F(SlowClients, OversizedHeadersAreAnswered431) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"one 200 KiB header", "X-Big: " + std::string(200 << 10, 'a') + "\r\n"},
      {"one 10 KiB header", "X-Big: " + std::string(10 << 10, 'a') + "\r\n"},
      {"100 headers of 1 KiB", [] {
         std::string h;
         for (int i = 0; i < 100; ++i) h += "X-H" + std::to_string(i) + ": " + std::string(1 << 10, 'b') + "\r\n";
         return h;
       }()},
  };
  for (const auto& [name, headers] : cases) {
    const int fd = connect_from(d().port(), "127.0.0.1");
    ASSERT_GE(fd, 0);
    send_all(fd, "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n" + headers + "\r\n");  // may be cut short by the daemon
    const auto [answer, closed] = read_until_closed(fd, 10.0);
    ::close(fd);
    EXPECT_EQ(answer.substr(0, 12), "HTTP/1.1 431") << name << ": " << answer.substr(0, 300);
    EXPECT_NE(answer.find("application/problem+json"), std::string::npos) << name << ": " << answer.substr(0, 300);
    EXPECT_NE(answer.find("\"status\":431"), std::string::npos) << name << ": " << answer.substr(0, 300);
    EXPECT_TRUE(closed) << name;
  }
  // A long request line stays 414 (cpp-httplib's own answer), also as problem+json.
  const auto r = d().get("/api/v1/health?x=" + std::string(10 << 10, 'u'));
  ASSERT_TRUE(r);
  EXPECT_TRUE(is_problem(r, 414));
  EXPECT_EQ(d().get("/api/v1/health")->status, 200);
}

}  // namespace
}  // namespace fftune::testing
