#pragma once
/// @file
/// Polynomial feedforward bases: velocity, acceleration, jerk and snap of a reference, the
/// regressors of seed 000 eq. 13–14 and the basis Ψ of seed 001 eq. 4–6.
///
/// Two alignments of the same derivatives (see trajectory/reference.h for the convention):
///  - kPlanned: the planned derivatives d^{(i)} of the integration chain (seed 000 Fig. 5), each
///    about half a sample ahead of the one before — what seed 000 fits (eq. 14);
///  - kBackwardDifference: ψ_i(z^{-1}) r, the backward differences of seed 001 eq. 6, i.e. the
///    planned derivative delayed by i samples: ψ_i(z^{-1}) r = z^{-i} d^{(i)}. This is a causal
///    FIR (all poles at the origin) and has zero static gain (seed 001 eq. 7).
/// The two give different coefficients for the same plant: a delay of one sample on the
/// acceleration trades acceleration for jerk (seed 000 sec. IV, m_j = m(τ + T/2 − T)).
#include <Eigen/Core>
#include <string>
#include <vector>
#include "core/lti/state_space.h"
#include "core/signal/signal.h"
#include "core/trajectory/reference.h"

namespace fftune {

/// One basis function; its number is the derivative order. kPosition (order 0, the static-gain
/// term) is not in seed 001's basis, whose motion stages have no stiffness (eq. 7: Ψ has zero
/// static gain); a plant with a finite static gain — a piezo nanopositioner, seed 003 — needs it:
/// there the 4-parameter polynomial basis C_3 of seed 003 is position … jerk.
enum class BasisTerm { kPosition = 0, kVelocity = 1, kAcceleration = 2, kJerk = 3, kSnap = 4 };
enum class BasisAlignment { kPlanned, kBackwardDifference };

/// "position", "velocity", "acceleration", "jerk", "snap" / "planned", "backward_difference".
std::string to_string(BasisTerm term);
/// The inverse of to_string(BasisTerm). @throws InvalidArgument(field) for another name.
BasisTerm basis_term_from_string(const std::string& name, const std::string& field);
std::string to_string(BasisAlignment alignment);
/// SI unit of a coefficient of that term for an axis with the given input and output units,
/// e.g. "N s/m" for velocity on N → m, "N s²/m" for acceleration (input · s^order / output, with
/// Unicode superscripts up to snap), "V/m" for position.
std::string coefficient_unit(BasisTerm term, const std::string& input_unit, const std::string& output_unit);

/// Which terms, in which order (the columns of the regressor), and the alignment.
struct BasisSpec {
  std::vector<BasisTerm> terms{BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap};
  BasisAlignment alignment = BasisAlignment::kPlanned;
};
/// @throws InvalidArgument(field) for an empty term list or a repeated term.
void validate(const BasisSpec& spec, const std::string& field);

/// The regressor of one reference channel: N × terms, column t = the term's derivative in the
/// spec's alignment (seed 000 eq. 14).
/// @throws InvalidArgument("channel") if out of range; as validate().
Eigen::MatrixXd basis_regressor(const Reference& reference, const BasisSpec& spec, Eigen::Index channel);

/// Ψ applied to an arbitrary signal w (one channel, zero before k = 0): column t is
/// ψ_order(z^{-1}) w = ((1 − z^{-1})/T)^order w (seed 001 eq. 6). Used for Φ = Ψ C^{-1} y and
/// the instruments Z = Ψ C^{-1} r of seed 001 eq. 15 and 19.
Eigen::MatrixXd backward_difference_basis(const Eigen::Ref<const Eigen::VectorXd>& w, const std::vector<BasisTerm>& terms,
                                          double sample_time_s);

/// The basis feedforward as a causal LTI system (kBackwardDifference only):
///   C_ff(z) = Σ_t θ_t ψ_t(z^{-1}),
/// a FIR of order ≤ 4 with all poles at z = 0 (seed 001 Definition 2). SISO.
/// @throws InvalidArgument("coefficients") unless one finite coefficient per term.
StateSpace basis_system(const std::vector<BasisTerm>& terms, const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                        double sample_time_s);

}  // namespace fftune
