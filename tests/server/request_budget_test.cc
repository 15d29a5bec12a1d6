// RequestBudget (server/http/request_budget.h): head scanning, header size limits and the
// head and body deadlines, against hand-computed values.
#include "server/http/request_budget.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace fftune::server {
namespace {

using Clock = RequestBudget::Clock;
using std::chrono::milliseconds;

RequestLimits limits() {
  RequestLimits l;
  l.header_timeout = milliseconds(10'000);
  l.body_grace = milliseconds(4'000);
  l.min_body_bytes_per_s = 1000.0;
  l.max_header_bytes = 200;
  l.max_header_line_bytes = 40;
  return l;
}

bool feed(RequestBudget& b, const std::string& s, Clock::time_point t) { return b.consume(s.data(), s.size(), t); }

TEST(RequestBudget, HeadDeadlineCountsFromTheFirstByteWhateverArrivesInBetween) {
  RequestBudget b(limits());
  const Clock::time_point t0{};
  b.start(t0);
  EXPECT_EQ(b.deadline(), t0 + milliseconds(10'000));
  // One byte a second (slowloris) does not move it.
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(feed(b, "G", t0 + milliseconds(1000 * i)));
  EXPECT_EQ(b.deadline(), t0 + milliseconds(10'000));
  EXPECT_EQ(b.phase(), RequestBudget::Phase::kHead);
  b.timed_out();
  EXPECT_EQ(b.breach(), RequestBudget::Breach::kHeaderTimeout);
}

TEST(RequestBudget, TheEmptyLineEndsTheHeadAndBodyBytesEarnTimeAtTheMinimumRate) {
  RequestBudget b(limits());
  const Clock::time_point t0{};
  b.start(t0);
  // The head's end and 500 body bytes arrive in one read at t = 2 s.
  const std::string head = "POST /x HTTP/1.1\r\nHost: a\r\nContent-Length: 9000\r\n\r\n";
  ASSERT_TRUE(feed(b, head + std::string(500, 'b'), t0 + milliseconds(2000)));
  EXPECT_EQ(b.phase(), RequestBudget::Phase::kBody);
  EXPECT_EQ(b.head_bytes(), head.size());
  EXPECT_EQ(b.body_bytes(), 500u);
  // body start 2 s + grace 4 s + 500 B / (1000 B/s) = 6.5 s
  EXPECT_EQ(b.deadline(), t0 + milliseconds(6500));
  ASSERT_TRUE(feed(b, std::string(1500, 'b'), t0 + milliseconds(3000)));
  EXPECT_EQ(b.deadline(), t0 + milliseconds(8000));
  b.timed_out();
  EXPECT_EQ(b.breach(), RequestBudget::Breach::kBodyTimeout);
}

TEST(RequestBudget, ABareLineFeedOrTheRequestLineAloneDoesNotEndTheHead) {
  RequestBudget b(limits());
  b.start(Clock::time_point{});
  ASSERT_TRUE(feed(b, "GET / HTTP/1.1\r\n", Clock::time_point{}));
  EXPECT_EQ(b.phase(), RequestBudget::Phase::kHead);
  ASSERT_TRUE(feed(b, "\n", Clock::time_point{}));  // cpp-httplib skips a line without CR LF
  EXPECT_EQ(b.phase(), RequestBudget::Phase::kHead);
  ASSERT_TRUE(feed(b, "\r\n", Clock::time_point{}));
  EXPECT_EQ(b.phase(), RequestBudget::Phase::kBody);
  EXPECT_EQ(b.breach(), RequestBudget::Breach::kNone);
}

TEST(RequestBudget, HeadersBeyondTheTotalAreRefusedAndALongLineIsRemembered) {
  RequestBudget b(limits());
  b.start(Clock::time_point{});
  ASSERT_TRUE(feed(b, "GET / HTTP/1.1\r\n", Clock::time_point{}));  // 16 bytes
  ASSERT_TRUE(feed(b, "X: " + std::string(50, 'a') + "\r\n", Clock::time_point{}));  // a 55-byte line > 40
  EXPECT_EQ(b.breach(), RequestBudget::Breach::kHeadersTooLarge);
  RequestBudget c(limits());
  c.start(Clock::time_point{});
  ASSERT_TRUE(feed(c, "GET / HTTP/1.1\r\n", Clock::time_point{}));
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(feed(c, "X-" + std::to_string(i) + ": " + std::string(20, 'a') + "\r\n", Clock::time_point{}));
  EXPECT_EQ(c.head_bytes(), 16u + 6u * 27u);  // 178 of 200
  EXPECT_FALSE(feed(c, "X-7: " + std::string(20, 'a') + "\r\n", Clock::time_point{}));
  EXPECT_EQ(c.breach(), RequestBudget::Breach::kHeadersTooLarge);
  EXPECT_EQ(c.head_bytes(), 200u);
}

TEST(RequestBudget, ARequestLineBeyondTheTotalIsTooLongNotTooLarge) {
  RequestBudget b(limits());
  b.start(Clock::time_point{});
  EXPECT_FALSE(feed(b, "GET /" + std::string(300, 'u'), Clock::time_point{}));
  EXPECT_EQ(b.breach(), RequestBudget::Breach::kRequestLineTooLong);
}

TEST(RequestBudget, StartResetsEverything) {
  RequestBudget b(limits());
  b.start(Clock::time_point{});
  feed(b, "GET / HTTP/1.1\r\n\r\nxyz", Clock::time_point{});
  b.timed_out();
  const Clock::time_point t1 = Clock::time_point{} + milliseconds(50'000);
  b.start(t1);
  EXPECT_EQ(b.phase(), RequestBudget::Phase::kHead);
  EXPECT_EQ(b.breach(), RequestBudget::Breach::kNone);
  EXPECT_EQ(b.head_bytes(), 0u);
  EXPECT_EQ(b.body_bytes(), 0u);
  EXPECT_EQ(b.deadline(), t1 + milliseconds(10'000));
}

TEST(RequestBudget, RejectsLimitsThatCannotWork) {
  RequestLimits l = limits();
  l.min_body_bytes_per_s = 0;
  EXPECT_THROW(
      {
        try {
          RequestBudget b(l);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("minimum body rate"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  l = limits();
  l.header_timeout = milliseconds(-1);
  EXPECT_THROW(RequestBudget{l}, std::invalid_argument);
}

}  // namespace
}  // namespace fftune::server
