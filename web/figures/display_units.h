#pragma once
/// @file
/// Choosing the display unit of a signal for plots and tables: metres shown as m, mm, µm or nm,
/// radians as rad, mrad or µrad, so that the numbers on an axis read 0.1 … 1000.

#include <string>

namespace fftune::figures {

struct DisplayUnit {
  double scale;      ///< multiply SI values by this
  std::string unit;  ///< e.g. "µm"
};

/// The unit for values up to max_abs of an SI unit ("m", "rad"; anything else is kept with
/// SI prefixes k, m, µ, n where they apply).
DisplayUnit display_unit(double max_abs, const std::string& si_unit);

/// "12.3 µm" style with 3 significant digits.
std::string format_with_unit(double value, const DisplayUnit& unit);

}  // namespace fftune::figures
