#include "storage/clock.h"

#include <cstdio>

namespace fftune::storage {

std::string format_utc_iso8601(std::chrono::system_clock::time_point time) {
  using namespace std::chrono;
  const auto ms = floor<milliseconds>(time);
  const auto day = floor<days>(ms);
  const year_month_day date{day};
  const hh_mm_ss<milliseconds> clock_time{ms - day};
  char text[32];
  std::snprintf(text, sizeof text, "%04d-%02u-%02uT%02d:%02d:%02d.%03dZ", static_cast<int>(date.year()),
                static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()),
                static_cast<int>(clock_time.hours().count()), static_cast<int>(clock_time.minutes().count()),
                static_cast<int>(clock_time.seconds().count()), static_cast<int>(clock_time.subseconds().count()));
  return text;
}

std::string system_clock_utc_iso8601() { return format_utc_iso8601(std::chrono::system_clock::now()); }

}  // namespace fftune::storage
