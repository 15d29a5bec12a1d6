#pragma once
/// @file
/// Continuous-time models and their zero-order-hold discretization.

#include "core/lti/state_space.h"
#include "core/lti/transfer_function.h"
#include "core/lti/zpk.h"

namespace fftune {

/// Diagonal Padé approximation of e^{-τ s} of order p (p zeros, p poles):
///   num(s) = Σ_k c_k (−τ s)^k,  den(s) = Σ_k c_k (τ s)^k,  c_k = (2p−k)! p! / ((2p)! k! (p−k)!).
/// Its Taylor series matches e^{-τ s} through s^{2p}. τ = 0 gives the constant 1.
/// @throws InvalidArgument("delay_s") for τ < 0 or non-finite; ("pade_order") unless 1 ≤ p ≤ 10.
TransferFunction pade(double delay_s, int order);

/// Zero-order-hold discretization by the augmented matrix exponential
///   exp([A B; 0 0] T) = [A_d B_d; 0 I],  C_d = C, D_d = D,
/// which needs no inverse of A (rigid-body plants have singular A).
/// @throws InvalidArgument("system") if the system is not continuous; ("sample_time_s") unless T > 0.
StateSpace discretize_zoh(const StateSpace& continuous, double sample_time_s);

/// A continuous SISO transfer function with input delay τ: the delay is replaced by its Padé
/// approximation of the given order (the model in series after it), then discretized by ZOH.
/// @throws as pade() and discretize_zoh(); InvalidArgument("num") for an improper model.
StateSpace discretize_zoh(const TransferFunction& continuous, double sample_time_s, int pade_order = 2);

/// Continuous zpk discretized by ZOH (via its well-conditioned cascade realization).
StateSpace discretize_zoh(const Zpk& continuous, double sample_time_s);

}  // namespace fftune
