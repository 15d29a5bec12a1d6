// The repository clock's ISO 8601 format.
#include "storage/clock.h"

#include <cctype>

#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::system_clock;

TEST(Clock, FormatsUtcWithMilliseconds) {
  // 1797281462 s after the epoch is 2026-12-14T20:51:02Z (date -u -d @1797281462).
  const system_clock::time_point time{milliseconds(1797281462123)};
  EXPECT_EQ(format_utc_iso8601(time), "2026-12-14T20:51:02.123Z");
}

TEST(Clock, TruncatesBelowAMillisecond) {
  const system_clock::time_point time =
      system_clock::time_point{milliseconds(1797281462999)} + std::chrono::microseconds(999);
  EXPECT_EQ(format_utc_iso8601(time), "2026-12-14T20:51:02.999Z");
}

TEST(Clock, FormatsTheEpoch) { EXPECT_EQ(format_utc_iso8601(system_clock::time_point{}), "1970-01-01T00:00:00.000Z"); }

TEST(Clock, SystemClockHasTheIsoShape) {
  // (std::regex trips GCC 12's -Wmaybe-uninitialized in the sanitizer build, hence by hand.)
  const std::string now = system_clock_utc_iso8601();
  const std::string shape = "dddd-dd-ddTdd:dd:dd.dddZ";
  ASSERT_EQ(now.size(), shape.size()) << now;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] == 'd') {
      EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(now[i]))) << now;
    } else {
      EXPECT_EQ(now[i], shape[i]) << now;
    }
  }
}

}  // namespace
}  // namespace fftune::storage::testing
