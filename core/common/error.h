#pragma once
/// @file
/// Typed errors of the numerics core.
///
/// Two kinds of failure are distinguished:
///  - a caller mistake (wrong dimensions, non-finite input, sample time <= 0, a model that does not
///    meet a documented precondition) throws InvalidArgument, which names the offending argument in
///    field() so that the server can answer 4xx with a JSON path;
///  - a computation that cannot produce a value although its input was valid (an eigenvalue
///    solver that did not converge) throws NumericalFailure.
/// Numerical *outcomes* (divergence, an unstable fit, ill-conditioning) are not errors: they are
/// fields of the returned result values.

#include <stdexcept>
#include <string>

namespace fftune {

/// A caller passed an argument that violates a documented precondition.
class InvalidArgument : public std::invalid_argument {
 public:
  /// @param field name (or dotted path) of the offending argument, e.g. "den" or "plant.A".
  /// @param message what is wrong, including the offending values.
  InvalidArgument(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)), reason_(message) {}

  /// Name of the offending argument.
  const std::string& field() const noexcept { return field_; }
  /// The message without the field prefix.
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

/// Thrown when a procedure is cancelled through its progress or keep-going callback.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// A numerical routine failed to produce a result for valid input (e.g. no convergence).
class NumericalFailure : public std::runtime_error {
 public:
  explicit NumericalFailure(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace fftune

/// Throws fftune::InvalidArgument(field, message) unless cond holds. The message expression is
/// evaluated only on failure. The check stays on in release builds.
#define FFTUNE_CHECK_ARG(cond, field, message)                  \
  do {                                                          \
    if (!(cond)) throw ::fftune::InvalidArgument((field), (message)); \
  } while (false)
