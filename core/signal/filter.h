#pragma once
/// @file
/// Filtering of finite signals — the one place for each kind (DESIGN.md "one concept, one place"):
/// causal (zero initial state), anticausal (zero final state), zero-phase FIR, and forward shifts.
/// Every routine is O(N · order) per channel and works on SISO (per channel) or MIMO systems.

#include <Eigen/Core>

#include "core/lti/state_space.h"
#include "core/lti/transfer_function.h"
#include "core/signal/signal.h"

namespace fftune {

/// Causal filtering with zero initial state:
///   x[k+1] = A x[k] + B u[k],  y[k] = C x[k] + D u[k],  x[0] = 0,  k = 0 … N−1.
/// @param sys discrete, with the signal's sample time; u has sys.inputs() channels.
/// @return y with sys.outputs() channels, same length and sample time.
/// @throws InvalidArgument("system") for a continuous system; ("signal") on a channel-count or
///         sample-time mismatch.
Signal filter_causal(const StateSpace& sys, const Signal& u);

/// Causal SISO filtering num/den (direct form II transposed, zero initial state) applied to each
/// channel of u independently.
/// @throws InvalidArgument("system") for an improper or continuous transfer function;
///         ("signal") on a sample-time mismatch.
Signal filter_causal(const TransferFunction& tf, const Signal& u);

/// Anticausal filtering with zero final state — the system run backwards in time:
///   x[k−1] = A x[k] + B u[k],  y[k] = C x[k] + D u[k],  x[N−1] = 0,  k = N−1 … 0.
/// Equal to reversing u in time, filtering causally, and reversing the result. Used for the
/// unstable modes of a stable inverse (seed 002 eq. 11–12), where A is the inverse of the
/// unstable causal dynamics.
/// @throws as filter_causal.
Signal filter_anticausal(const StateSpace& sys, const Signal& u);

/// How a centred FIR treats the samples it would need beyond the ends of the signal.
enum class FirEdge {
  kZero,         ///< samples outside [0, N) are zero
  kRenormalize,  ///< only taps that fall inside are used, rescaled to the full tap sum
                 ///< (a constant signal passes unchanged up to the ends)
};

/// Centred (non-causal) FIR, each channel:  y[k] = Σ_{i=−M}^{M} λ_i u[k − i], where
/// taps = (λ_{−M}, …, λ_0, …, λ_M) has odd length 2M + 1 (seed 002 eq. 14).
/// @throws InvalidArgument("taps") for an even or empty tap vector or non-finite taps.
Signal filter_fir_centered(const Eigen::Ref<const Eigen::VectorXd>& taps, const Signal& u, FirEdge edge);

/// Zero-phase FIR: filter_fir_centered with taps that must be symmetric (λ_{−i} = λ_i, to
/// 1e-12 relative), so its frequency response is real.
/// @throws InvalidArgument("taps") if they are not symmetric.
Signal filter_zero_phase_fir(const Eigen::Ref<const Eigen::VectorXd>& taps, const Signal& u, FirEdge edge);

/// Forward shift by d samples, y[k] = u[k + d] (the operator z^d); samples beyond the end are
/// zero. A negative d delays: y[k] = u[k − |d|] with zeros at the start.
Signal shift_forward(const Signal& u, int steps);

/// Per-channel forward shift: channel i is shifted by steps[i] (see shift_forward).
/// @throws InvalidArgument("steps") if steps has not one entry per channel.
Signal shift_forward(const Signal& u, const Eigen::Ref<const Eigen::VectorXi>& steps);

}  // namespace fftune
