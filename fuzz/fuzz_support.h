#pragma once
// Shared by the libFuzzer targets in fuzz/ (docs/reliability.md "Fuzzing"): how a harness
// reports a finding that is not a crash or a sanitizer report of its own — an unexpected
// exception, a broken postcondition. It aborts, which libFuzzer records as a crash and saves the
// input as an artifact.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <typeinfo>

namespace fftune::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fftune fuzz finding: %s\n", what.c_str());
  std::abort();
}

/// An exception a harness did not expect: its type and message as a finding.
[[noreturn]] inline void unexpected_exception(const char* where) {
  try {
    throw;
  } catch (const std::exception& e) {
    finding(std::string(where) + " threw an unexpected " + typeid(e).name() + ": " + e.what());
  } catch (...) {
    finding(std::string(where) + " threw a non-std exception");
  }
}

/// True if every number in `j` (recursively) is finite and no value is null. nlohmann keeps NaN
/// and ±Inf in a value and writes them as null, so a non-finite number in a response or a stored
/// document reaches a client, or the database, as null.
inline bool all_finite(const nlohmann::json& j) {
  if (j.is_null()) return false;
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_structured()) {
    for (const auto& v : j) {
      if (!all_finite(v)) return false;
    }
  }
  return true;
}

}  // namespace fftune::fuzz
