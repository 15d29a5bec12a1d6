#pragma once
/// @file
/// Sampled reference trajectories with their derivatives.
///
/// Convention for every reference (planned or sampled): the derivatives are those of the
/// integration chain of seed 000 Fig. 5 — forward-Euler integrators, x[k+1] = x[k] + T ẋ[k] —
/// so each derivative is the forward difference of the one before:
///   d^{(i+1)}[k] = (d^{(i)}[k+1] − d^{(i)}[k]) / T,   k = 0 … N−2,
/// and the last sample of every derivative is 0 (the trajectory is at rest after its end). Each
/// integration therefore leads by about half a sample: the planned acceleration is about one
/// sample ahead of the position (seed 000 sec. IV). The backward-difference basis of seed 001
/// eq. 6 is this chain delayed: ψ_i(z^{-1}) r = z^{-i} d^{(i)}.

#include "core/signal/signal.h"

namespace fftune {

/// Position (m, or rad for rotary axes) and its first four derivatives, one channel per axis.
struct Reference {
  Signal position;
  Signal velocity;
  Signal acceleration;
  Signal jerk;
  Signal snap;

  /// order 0 = position … 4 = snap. @throws InvalidArgument("order") outside 0…4.
  const Signal& derivative(int order) const;
  double sample_time_s() const { return position.sample_time_s(); }
  Eigen::Index length() const { return position.length(); }
  Eigen::Index channels() const { return position.channels(); }
};

/// A reference from sampled positions (N × channels), derivatives by forward differences as
/// above (the samples are taken as held after the end).
/// @throws InvalidArgument("position") for fewer than 2 samples or non-finite values;
///         ("sample_time_s") unless T > 0.
Reference reference_from_samples(const Eigen::Ref<const Eigen::MatrixXd>& position, double sample_time_s);

/// Derivative of a sampled signal by the forward difference above (last sample 0).
Signal forward_difference(const Signal& x);

}  // namespace fftune
