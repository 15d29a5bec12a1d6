#pragma once
/// @file
/// The repository's clock: where created_at and updated_at come from. Injected at construction so
/// that tests can fix time (STYLE.md "Clock and filesystem behind a small interface").

#include <chrono>
#include <functional>
#include <string>

namespace fftune::storage {

/// Returns the current time as ISO 8601 UTC with milliseconds, e.g. "2026-12-14T20:51:02.123Z".
/// Called concurrently from every thread that writes, so it must be thread-safe.
using Clock = std::function<std::string()>;

/// Formats a time point as ISO 8601 UTC with milliseconds ("YYYY-MM-DDTHH:MM:SS.mmmZ"), truncating
/// (not rounding) sub-millisecond digits. Valid for years 0000 … 9999.
std::string format_utc_iso8601(std::chrono::system_clock::time_point time);

/// The default clock: format_utc_iso8601(std::chrono::system_clock::now()). Thread-safe.
std::string system_clock_utc_iso8601();

}  // namespace fftune::storage
