#pragma once
/// @file
/// The data-driven step shared by iterative feedforward tuning (seed 001 eq. 14–15) and
/// model-data integrated ILC (seed 003 eq. 22–24): with C = C_fb + C_ff the two-degree-of-
/// freedom controller of the task just run (parallel structure, u = C_fb e + C_ff r),
///   y = S P C r + S v   ⇒   C^{-1} y = S P r + C^{-1} S v,
/// so C^{-1} y estimates S P r without a model of P. C^{-1} is often unstable (the zeros of
/// C_fb + C_ff move as C_ff is tuned); it is applied by the stable inversion of
/// inversion/stable_inversion.h — stable modes causally, unstable ones anticausally (seed 001
/// Remark 3, seed 003 eq. 24) — the one stable-inversion routine of the project.
#include "core/lti/state_space.h"
#include "core/signal/signal.h"

namespace fftune {

/// w = (C_fb + C_ff)^{-1} x and how much of it is exact.
struct LoopInverse {
  Signal signal;
  /// w[k] is exact for k < valid_samples = N − r, r the relative degree of C_fb + C_ff: the
  /// last r samples need x beyond the trial (the inverse runs r samples ahead) and use the held
  /// extension, exact only if the task really ended at rest. Estimators use the valid rows only.
  Eigen::Index valid_samples = 0;
};

/// w = (C_fb + C_ff)^{-1} x for a whole finite signal x: zero before k = 0 and held at its last
/// value after the end (x is a measured output or a reference, at rest when the task ends).
/// @param feedback C_fb, SISO, discrete.
/// @param feedforward C_ff, SISO, same sample time (a zero gain for none).
/// @throws InvalidArgument("feedback" | "feedforward") for non-SISO or mismatched systems, or a
///         C_fb + C_ff without an inverse; ("signal") on a sample-time mismatch.
LoopInverse apply_loop_inverse(const StateSpace& feedback, const StateSpace& feedforward, const Signal& x);

}  // namespace fftune
