#pragma once
/// @file
/// Number formatting for error messages (core has no I/O; these only build strings).

#include <Eigen/Core>
#include <string>

namespace fftune {

/// Formats a double with 6 significant digits ("%.6g"), "nan"/"inf" as such.
std::string format_number(double x);

/// Formats "rows×cols".
std::string format_shape(Eigen::Index rows, Eigen::Index cols);

}  // namespace fftune
