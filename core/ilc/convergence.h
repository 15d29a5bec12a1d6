#pragma once
/// @file
/// Frequency-domain analysis of first-order ILC (seed 002 sec. III-B, assumptions A1–A4):
/// the convergence condition max_ω |Q| σ̄(I − L P) < 1 (eq. 5), the frequency where
/// σ̄(I − L P) first reaches 1 (the bound Ω* on the Q bandwidth, sec. IV-B-2), and the predicted
/// asymptotic error (eq. 7). P may come from a model or from a measured frequency response.

#include <Eigen/Core>
#include <vector>

#include "core/ilc/q_filter.h"
#include "core/presets/presets.h"
#include "core/signal/signal.h"

namespace fftune {

struct ConvergenceAnalysis {
  Eigen::VectorXd frequencies_hz;
  Eigen::VectorXd sigma;      ///< σ̄(I − L P) at each frequency
  Eigen::VectorXd q;          ///< |Q|
  Eigen::VectorXd product;    ///< |Q| σ̄(I − L P)
  double max_product;
  double max_product_hz;
  bool converges;             ///< max_product < 1 (eq. 5)
  double first_failure_hz;    ///< lowest f with σ̄(I − L P) ≥ 1; +inf if none on the grid
};

/// From frequency responses at the given frequencies: P (the process from feedforward to error
/// — measured or a model, p × m) and L (m × p). @throws InvalidArgument("P"|"L") on size mismatch.
ConvergenceAnalysis analyze_convergence(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz, const std::vector<Eigen::MatrixXcd>& P,
                                        const std::vector<Eigen::MatrixXcd>& L, const QFilter& q);

/// Model-inversion ILC on an axis: L = γ P̂⁻¹ with P̂ the nominal process (S G or T by structure;
/// the stable inverse's frequency response is exactly P̂⁻¹ on the unit circle), P the process of
/// the axis's true plant (its simulator) with the same feedback. A log grid of `points` up to the
/// Nyquist frequency.
ConvergenceAnalysis analyze_model_inversion(const AxisModel& axis, double gamma, const QFilter& q, int points = 2000);

/// The process from the feedforward input to the tracking error of a plant under the axis's
/// feedback: S G (parallel) or T (serial) — seed 002 eq. 1.
StateSpace feedforward_process(const StateSpace& plant, const StateSpace& feedback, FeedforwardStructure structure);

/// Predicted asymptotic error of eq. 7, E∞ = {I − P[I − Q(I − LP)]⁻¹ Q L} S R, evaluated with the
/// DFT of the zero-padded reference (A4: a long trial; the finite-trial value differs near the ends).
/// LTI Q only. @throws InvalidArgument("q") for an LTV Q.
Signal predicted_asymptotic_error(const AxisModel& axis, double gamma, const QFilter& q, const Signal& reference_position);

}  // namespace fftune
