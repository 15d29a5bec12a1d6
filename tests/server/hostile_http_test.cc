// The transport and the request bodies against a hostile client (issue 19), byte for byte over a
// socket to a real `fftuned serve --auth on`: framing (duplicate, non-decimal and negative
// Content-Length, Content-Length with chunked, unknown codings, GET with a body), no body read
// and no 100 Continue before the token is checked, per-endpoint body limits enforced from the
// head and while reading, Range ignored, HEAD's Content-Length, an empty POST answered at once;
// then the answers: bounded error texts, no NUL-cut messages, UTF-8 pages, CSV cells that do not
// run as formulas, next= kept on this server, lower-case "bearer".
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "server/auth/access.h"
#include "server/http/utf8.h"
#include "tests/server/daemon_fixture.h"
#include "tests/server/raw_http.h"

namespace fftune::testing {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class HostileHttp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/fftune-hostile-http-XXXXXX";
    dir_ = new std::string(mkdtemp(tmpl));
    const std::string storage = "sqlite:" + *dir_ + "/fftune.db";
    admin_ = new std::string(create_token(storage, "root", "admin"));
    daemon_ = new Daemon("--auth on --max-connections-per-peer 0", *dir_);
  }
  static void TearDownTestSuite() {
    // docs/reliability.md: peak RSS under the hostile suite at the default limits ≤ 1 GiB.
    const double peak = rss_mib(daemon_->pid(), true);
    std::printf("[ memory ] HostileHttp: fftuned's peak RSS %.0f MiB\n", peak);
    EXPECT_LT(peak, 1024.0);
    EXPECT_TRUE(daemon_->running());
    delete daemon_;
    std::system(("rm -rf '" + *dir_ + "'").c_str());
    delete dir_;
    delete admin_;
  }
  static std::string auth() { return "Authorization: Bearer " + *admin_ + "\r\n"; }
  static RawResponse exchange(const std::string& request, double timeout_s = 10.0) { return raw_exchange(daemon_->port(), request, timeout_s); }
  static httplib::Headers bearer() { return {{"Authorization", "Bearer " + *admin_}}; }
  static httplib::Client client() {
    httplib::Client c("127.0.0.1", daemon_->port());
    c.set_read_timeout(60, 0);
    return c;
  }
  static std::string* dir_;
  static std::string* admin_;
  static Daemon* daemon_;
};

std::string* HostileHttp::dir_ = nullptr;
std::string* HostileHttp::admin_ = nullptr;
Daemon* HostileHttp::daemon_ = nullptr;

TEST_F(HostileHttp, AmbiguousFramingIsA400AndTheConnectionCloses) {
  const std::string head = "POST /api/v1/axes HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + auth();
  // Two different lengths: the first used to win and the rest was served as a second request.
  const std::string smuggled = "GET /api/v1/tokens HTTP/1.1\r\nHost: x\r\n" + auth() + "\r\n";
  struct Case {
    std::string name, headers, body;
    int status;
  };
  const std::vector<Case> cases = {
      {"two Content-Lengths", "Content-Length: 2\r\nContent-Length: " + std::to_string(2 + smuggled.size()) + "\r\n", "{}" + smuggled, 400},
      {"Content-Length and chunked", "Content-Length: 2\r\nTransfer-Encoding: chunked\r\n", "2\r\n{}\r\n0\r\n\r\n", 400},
      {"hexadecimal length", "Content-Length: 0x10\r\n", "{}", 400},
      {"negative length", "Content-Length: -1\r\n", "{}", 400},
      {"length with a sign", "Content-Length: +2\r\n", "{}", 400},
      {"gzip coding", "Transfer-Encoding: gzip\r\n", "{}", 501},
      {"two codings", "Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n", "2\r\n{}\r\n0\r\n\r\n", 400},
  };
  for (const Case& c : cases) {
    const auto start = Clock::now();
    const RawResponse r = exchange(head + c.headers + "\r\n" + c.body);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.raw.substr(0, 400);
    EXPECT_TRUE(r.closed) << c.name;
    EXPECT_LT(seconds_since(start), 2.0) << c.name << ": answered only after " << seconds_since(start) << " s";
    EXPECT_EQ(r.raw.find("HTTP/1.1", 10), std::string::npos) << c.name << ": a second answer was sent: " << r.raw.substr(0, 600);
  }
  const RawResponse get_with_body = exchange("GET /api/v1/health HTTP/1.1\r\nHost: x\r\nContent-Length: " + std::to_string(smuggled.size()) +
                                             "\r\n\r\n" + smuggled);
  EXPECT_EQ(get_with_body.status, 400) << get_with_body.raw.substr(0, 300);
  EXPECT_EQ(get_with_body.raw.find("HTTP/1.1", 10), std::string::npos) << get_with_body.raw.substr(0, 600);
  EXPECT_EQ(body_json(client().Get("/api/v1/axes", bearer()))["total"], 0);  // nothing was created
}

TEST_F(HostileHttp, NoTokenGetsItsAnswerBeforeAnyBodyByteAndNo100Continue) {
  // 200 MB announced, nothing sent: the answer must come at once, without 100 Continue.
  for (const std::string expect : {"", "Expect: 100-continue\r\n"}) {
    const int fd = connect_from(daemon_->port());
    ASSERT_GE(fd, 0);
    const auto start = Clock::now();
    send_all(fd, "POST /api/v1/axes/1/trials HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 209715200\r\n" + expect + "\r\n");
    const auto [bytes, closed] = read_until_closed(fd, 5.0);
    ::close(fd);
    const RawResponse r = parse_raw_response(bytes);
    EXPECT_EQ(r.status, 401) << bytes.substr(0, 300);
    EXPECT_TRUE(closed);
    EXPECT_LT(seconds_since(start), 1.5);
    EXPECT_EQ(bytes.find("100 Continue"), std::string::npos) << bytes.substr(0, 300);
  }
  // With the token, 100 Continue comes, and a body over the endpoint's limit is refused from
  // its announced length, before it is sent.
  const RawResponse big_token = exchange("POST /api/v1/tokens HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + auth() +
                                         "Content-Length: 5000000\r\nExpect: 100-continue\r\n\r\n", 5.0);
  EXPECT_EQ(big_token.status, 413) << big_token.raw.substr(0, 300);
  EXPECT_NE(big_token.body.find("1 MiB"), std::string::npos) << big_token.body;
}

TEST_F(HostileHttp, AChunkedBodyIsCutOffAtTheEndpointsLimitWhileItArrives) {
  const int fd = connect_from(daemon_->port());
  ASSERT_GE(fd, 0);
  send_all(fd, "POST /api/v1/tokens HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + auth() + "Transfer-Encoding: chunked\r\n\r\n");
  const std::string chunk(64 << 10, ' ');
  char size[16];
  std::snprintf(size, sizeof size, "%zx\r\n", chunk.size());
  int sent = 0;
  for (; sent < 64; ++sent) {  // up to 4 MiB, the limit is 1 MiB
    if (!send_all(fd, std::string(size) + chunk + "\r\n")) break;
  }
  const auto [bytes, closed] = read_until_closed(fd, 5.0);
  ::close(fd);
  EXPECT_EQ(parse_raw_response(bytes).status, 413) << bytes.substr(0, 300);
  EXPECT_TRUE(closed);
}

TEST_F(HostileHttp, RangeIsIgnoredAndHeadCarriesTheLengthOfTheGet) {
  const RawResponse plain = exchange("GET /openapi.json HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  ASSERT_EQ(plain.status, 200);
  // 2 500 ranges of the whole document ("0-") fit in the 8 KiB a header line may have: 474 MB
  // of parts before (issue 19).
  std::string ranges = "bytes=0-";
  for (int i = 1; i < 2500; ++i) ranges += ",0-";
  const RawResponse ranged = exchange("GET /openapi.json HTTP/1.1\r\nHost: x\r\nConnection: close\r\nRange: " + ranges + "\r\n\r\n", 20.0);
  EXPECT_EQ(ranged.status, 200);
  EXPECT_EQ(ranged.body.size(), plain.body.size());  // not 474 MB of parts
  const RawResponse head = exchange("HEAD /openapi.json HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(head.status, 200);
  ASSERT_EQ(head.headers.count("content-length"), 1u);
  EXPECT_EQ(head.headers.find("content-length")->second, std::to_string(plain.body.size()));
  EXPECT_TRUE(head.body.empty());
}

TEST_F(HostileHttp, APostWithoutABodyIsAnsweredAtOnce) {
  const auto start = Clock::now();
  const RawResponse r = exchange("POST /api/v1/jobs/12345/cancel HTTP/1.1\r\nHost: x\r\nConnection: close\r\n" + auth() + "\r\n");
  EXPECT_LT(seconds_since(start), 2.0);
  EXPECT_NE(r.status, 408) << r.raw.substr(0, 300);
  EXPECT_NE(r.status, 0);
}

TEST_F(HostileHttp, TheBearerSchemeIsReadInAnyCaseAndOnlyOneAuthorizationIsTaken) {
  for (const std::string scheme : {"Bearer", "bearer", "BEARER", "bEaReR"}) {
    const RawResponse r = exchange("GET /api/v1/me HTTP/1.1\r\nHost: x\r\nConnection: close\r\nAuthorization: " + scheme + "  " + *admin_ + "\r\n\r\n");
    EXPECT_EQ(r.status, 200) << scheme << ": " << r.raw.substr(0, 300);
  }
  const RawResponse two = exchange("GET /api/v1/me HTTP/1.1\r\nHost: x\r\nConnection: close\r\n" + auth() + "Authorization: Bearer x\r\n\r\n");
  EXPECT_EQ(two.status, 400) << two.raw.substr(0, 300);
  const RawResponse basic = exchange("GET /api/v1/me HTTP/1.1\r\nHost: x\r\nConnection: close\r\nAuthorization: Basic " + *admin_ + "\r\n\r\n");
  EXPECT_EQ(basic.status, 401);
}

TEST_F(HostileHttp, ErrorTextsAreBoundedWholeAndUtf8) {
  // A 10 MB number was echoed whole in the parse error.
  const std::string huge = "{\"name\": " + std::string(10 << 20, '9') + "}";
  const auto r = client().Post("/api/v1/axes", bearer(), huge, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_LT(r->body.size(), 2000u) << r->body.substr(0, 300);
  // A NUL (%00 in a value) cut the message where it stood.
  const auto nul = client().Post("/api/v1/jobs", bearer(), R"({"kind": "ff\u0000fit", "params": {}})", "application/json");
  ASSERT_TRUE(nul);
  EXPECT_TRUE(is_problem(nul, 400, "kind"));
  EXPECT_NE(nul->body.find("known: "), std::string::npos) << nul->body;
  // Pages and errors that echo what was sent are UTF-8 whatever bytes it held.
  for (const std::string target : {"/reports/%FF", "/reports?section=%FF%FE", "/reports/axes/%C0%AF", "/api/v1/axes?name=%FF"}) {
    const RawResponse page = exchange("GET " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n" + auth() + "\r\n");
    EXPECT_NE(page.status, 0) << target;
    EXPECT_LT(page.status, 500) << target;
    EXPECT_TRUE(server::is_valid_utf8(page.body)) << target << ": " << page.body.substr(0, 300);
  }
}

TEST_F(HostileHttp, CsvCellsThatASpreadsheetWouldRunAreNeutralised) {
  const Json axis = body_json(client().Post("/api/v1/axes", bearer(), Json{{"name", "=HYPERLINK(\"http://evil.example\",\"x\")"}, {"preset", "dai-double-mass"}}.dump(), "application/json"));
  ASSERT_TRUE(axis.contains("id")) << axis.dump();
  const Json ref = body_json(client().Post("/api/v1/references", bearer(),
                                           Json{{"name", "@SUM(A1:A9)"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.001},
                                                {"velocity", 0.1}, {"acceleration", 5}, {"jerk", 1000}, {"snap", 1e6}}.dump(),
                                           "application/json"));
  ASSERT_TRUE(ref.contains("id")) << ref.dump();
  const auto trial = client().Post("/api/v1/axes/" + std::to_string(axis["id"].get<int>()) + "/simulate", bearer(),
                                   Json{{"reference_id", ref["id"]}}.dump(), "application/json");
  ASSERT_EQ(trial->status, 201) << trial->body;
  const auto csv = client().Get("/reports?section=trials&format=csv", bearer());
  ASSERT_EQ(csv->status, 200);
  EXPECT_NE(csv->body.find("\"'=HYPERLINK("), std::string::npos) << csv->body;
  EXPECT_NE(csv->body.find("'@SUM(A1:A9)"), std::string::npos) << csv->body;
  for (std::size_t at = 0; (at = csv->body.find('\n', at)) != std::string::npos; ++at) {
    for (const char c : {'=', '+', '@'}) {
      EXPECT_NE(csv->body[at + 1 < csv->body.size() ? at + 1 : at], c) << csv->body;
    }
  }
  // Numbers keep their sign: a negative value is data, not a formula.
  const auto signals = client().Get("/api/v1/trials/" + std::to_string(body_json(trial)["id"].get<int>()) + "/signals?format=csv", bearer());
  ASSERT_EQ(signals->status, 200);
  EXPECT_EQ(signals->body.find(",'-"), std::string::npos);
  EXPECT_NE(signals->body.find(",-"), std::string::npos);
}

TEST_F(HostileHttp, TheLoginFormSendsABrowserOnlyToAPathOfThisServer) {
  const auto login = [](const std::string& next) {
    const std::string body = "token=" + *admin_ + "&next=" + next;
    return exchange("POST /login HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Type: application/x-www-form-urlencoded\r\nContent-Length: " +
                    std::to_string(body.size()) + "\r\n\r\n" + body);
  };
  for (const std::string next : {"/%09/evil.example", "/%0A/evil.example", "%2F%2Fevil.example", "/%5Cevil.example", "/\\evil.example",
                                 "https://evil.example", "/%E2%80%AE/evil", "/ /evil.example", "/..//evil.example"}) {
    const RawResponse r = login(next);
    ASSERT_EQ(r.status, 303) << next << ": " << r.raw.substr(0, 300);
    EXPECT_EQ(r.headers.find("location")->second, "/reports") << next;
  }
  const RawResponse kept = login("%2Freports%2Faxes%2F1%3Fwindow%3D5");
  EXPECT_EQ(kept.headers.find("location")->second, "/reports/axes/1?window=5");
}

TEST_F(HostileHttp, ClientsWithoutATokenCannotMakeTheDaemonGrow) {
  // Eight clients announcing 256 MiB each took the daemon to 3.2 GB before the token check.
  const double before = rss_mib(daemon_->pid());
  reset_peak_rss(daemon_->pid());
  std::vector<std::thread> clients;
  for (int i = 0; i < 8; ++i) {
    clients.emplace_back([] {
      const int fd = connect_from(daemon_->port());
      if (fd < 0) return;
      send_all(fd, "POST /api/v1/axes/1/trials HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 268435456\r\n\r\n");
      const std::string block(1 << 20, '1');
      for (int k = 0; k < 32 && send_all(fd, block); ++k) {
      }
      read_until_closed(fd, 5.0);
      ::close(fd);
    });
  }
  for (auto& c : clients) c.join();
  const double grew = rss_mib(daemon_->pid(), true) - before;
  std::printf("[ memory ] 8 clients without a token, 256 MiB announced each: peak RSS grew %.1f MiB\n", grew);
  EXPECT_LT(grew, 64.0);
  EXPECT_EQ(client().Get("/api/v1/health")->status, 200);
}

TEST_F(HostileHttp, ARefusedOversizedUploadCostsLittleMoreThanItsBody) {
  // A refused 200 MB trial upload took 4.4 GB and 19 s: its signal, 30 × the sample limit, was
  // parsed into a DOM to be refused.
  const Json axis = body_json(client().Post("/api/v1/axes", bearer(), Json{{"name", "big"}, {"preset", "dai-double-mass"}}.dump(), "application/json"));
  std::string body = "{\"signals\": {\"e\": [";
  body.reserve(100u << 20);
  while (body.size() < (100u << 20)) body += "1.234567890123e-05,";
  body.back() = ']';
  body += "}}";
  const double before = rss_mib(daemon_->pid());
  reset_peak_rss(daemon_->pid());
  const auto start = Clock::now();
  const auto r = client().Post("/api/v1/axes/" + std::to_string(axis["id"].get<int>()) + "/trials", bearer(), body, "application/json");
  const double took = seconds_since(start);
  const double grew = rss_mib(daemon_->pid(), true) - before;
  std::printf("[ memory ] refused %.0f MiB trial upload: %.2f s, peak RSS grew %.0f MiB\n", body.size() / 1048576.0, took, grew);
  ASSERT_TRUE(r);
  EXPECT_TRUE(is_problem(r, 400, "signals.e"));
  EXPECT_LT(grew, 1.6 * static_cast<double>(body.size()) / 1048576.0);
  EXPECT_LT(took, 10.0);
}

TEST(LoopbackAddress, IsDecidedOnTheAddressNotItsSpelling) {
  for (const std::string a : {"127.0.0.1", "127.1.2.3", "::1", "::ffff:127.0.0.1", "localhost"}) EXPECT_TRUE(server::is_loopback_address(a)) << a;
  for (const std::string a : {"127.0.0.1.example", "0.0.0.0", "::", "10.0.0.1", "128.0.0.1", "::ffff:10.0.0.1", "", "127.0.0.1 "}) {
    EXPECT_FALSE(server::is_loopback_address(a)) << a;
  }
}

}  // namespace
}  // namespace fftune::testing
