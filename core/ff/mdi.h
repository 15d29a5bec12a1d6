#pragma once
/// @file
/// Model-data integrated ILC, seed 003 Procedure 1 and Theorem 2.
///
/// Controller (eq. 16–20): from the nominal plant P = k B_s B_u / A (inversion/
/// approximate_inverse.h factorize_zeros), the model-based part C_mb = A / (z^d B_s) and the
/// data-based FIR C_db = Σ_{j=1}^{n} θ_j z^{-j}, so that
///   u_ff = C_db C_mb r = Σ_j θ_j z^{-(j−1)} G₀ r,   G₀ = z^{-1} C_mb = A / (z^{d+1} B_s),
/// G₀ proper and stable (B_s holds the zeros strictly inside the unit circle), so C_ff is
/// causal and stable for every θ; the FIR compensates the uninverted B_u, the gain 1/k and the
/// model error. Two structures (MdiStructure):
///  - kLiteral: d = deg A − deg B_s, the smallest d that makes C_mb causal, as eq. 16 defines it
///    and eq. 33 prints it for the piezo (z³); with taps z^{-1} … z^{-n}, C_ff = z^{-1} · (a
///    biproper filter): u_ff(k) uses r up to k − 1.
///  - kShifted: d one less (z² for the piezo), i.e. the same taps one sample earlier, z⁰ … z^{-(n−1)}
///    on the literal C_mb: C_ff biproper, u_ff(k) uses r(k). For a plant of relative degree 1 with
///    a NMP pair (the piezo) the inverse wants a preview, which neither FIR can give; the shifted
///    one is one sample nearer to it (docs/reproductions.md: the measured comparison).
/// Update (Theorem 2, eq. 23–28) from the task just run (r_i, y_i, e_i, θ_i):
///   w   = (C_fb + C_ff(θ_i))^{-1} y_i                 (eq. 22, by stable inversion, eq. 24)
///   R_j = z^{-(j−1)} G₀ w       (N × n: the change of the predicted error per unit θ_j)
///   U_j = z^{-(j−1)} G₀ r_i     (u_ff = U θ)
///   Z_j = z^{-j} r_i            (the instruments of eq. 26)
///   ê(θ) = e_i − R (θ − θ_i)                           (eq. 23)
///   J(θ) = w_e ‖Z̃ᵀ ê(θ)‖² + w_u ‖U θ‖² + w_du ‖U (θ − θ_i)‖²      (eq. 25)
/// with Z̃ = Z (ZᵀZ)^{-1/2}, i.e. ‖Z̃ᵀ ê‖ is the norm of ê projected on the instrument space. The
/// paper writes WᵀW_e with W_e N × N, which does not conform; the orthonormalised instruments
/// make the three terms commensurate (all in squared signal units, as in the NOILC cost of
/// Theorem 1) and reduce to the basic IV estimate (Z̃ᵀR) Δθ = Z̃ᵀe when w_u = w_du = 0. Minimizer:
///   H θ_{i+1} = w_e (Z̃ᵀR)ᵀ Z̃ᵀ (e_i + R θ_i) + w_du UᵀU θ_i,
///   H = w_e (Z̃ᵀR)ᵀ(Z̃ᵀR) + (w_u + w_du) UᵀU.
/// Everything is computed by filtering (O(N·order) per column) and n × n algebra; the lifted
/// N × N form (mdi_update_lifted) is the test oracle.
///
/// Assumptions: SISO plant with at least one pole, parallel feedforward, r, y, e of one task at
/// the plant's sample time, at rest before k = 0.
#include <Eigen/Core>
#include <optional>
#include <string>
#include "core/ff/iv_tuning.h"
#include "core/lti/state_space.h"
#include "core/lti/zpk.h"
#include "core/signal/signal.h"

namespace fftune {

/// Where the FIR sits relative to the model part (file comment).
enum class MdiStructure { kLiteral, kShifted };
/// "literal" | "shifted".
std::string to_string(MdiStructure structure);
/// @throws InvalidArgument("structure") for another name.
MdiStructure mdi_structure_from_string(const std::string& name);

/// G₀ = z^{-1} C_mb = A / (z^{d+1} B_s), monic over monic. The structure is in G₀ and d alone:
/// the controller applies Σ_j θ_j z^{-(j−1)} G₀ either way.
struct MdiModelPart {
  Zpk g0;                          ///< the factored form (display, storage); see realization
  int paper_d = 0;                 ///< d of eq. 16: deg A − deg B_s (literal) or one less (shifted)
  Eigen::VectorXcd excluded_zeros; ///< B_u: zeros not inverted (|z| ≥ radius)
  double plant_gain = 0.0;         ///< k of the nominal plant
  /// G₀ in state space, what the controller runs when set: k · G_c of
  /// inversion/approximate_inverse.h cancellable_inverse (G_c = A/(k z^{r+n_u} B_s)), computed
  /// without a factored form. Unset for a part rebuilt from its stored zpk: then g0 is realized.
  std::optional<StateSpace> realization = std::nullopt;
  /// The system the controller runs: realization, or g0 realized.
  StateSpace g0_system() const;
};
/// From the nominal plant in state space (cancellable_inverse); g0 is its factored form for
/// display (approximate where the plant's own zpk would be).
/// @param radius zeros with |z| ≥ radius go to B_u (1: the non-minimum-phase zeros).
/// @throws InvalidArgument("plant") unless SISO and discrete with a pole; ("structure") for
///         kShifted when deg A = deg B_s (C_mb would be improper).
MdiModelPart mdi_model_part(const StateSpace& nominal_plant, double radius = 1.0, MdiStructure structure = MdiStructure::kShifted);

struct MdiController {
  MdiModelPart model;
  Eigen::VectorXd theta;  ///< θ_1 … θ_n
  /// u_ff = Σ_j θ_j z^{-(j−1)} G₀ r (one channel). @throws InvalidArgument("reference") on a
  /// sample-time mismatch.
  Signal feedforward(const Signal& reference) const;
  /// C_ff as one causal LTI system (FIR after G₀).
  StateSpace system() const;
  /// C_ff(e^{j2πfT}).
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;
};

struct MdiSettings {
  int taps = 4;          ///< n
  double we = 1.0;       ///< > 0
  double wu = 0.0;       ///< ≥ 0
  double wdu = 0.0;      ///< ≥ 0
  /// kInstrumentalVariable: the paper's criterion ‖Z̃ᵀ ê‖² (eq. 25–26), unbiased under
  /// measurement noise but blind to the part of ê outside the n-dimensional instrument space
  /// (with n taps and w_u = w_du = 0 it solves Zᵀ ê = 0, not min ‖ê‖); kLeastSquares: ‖ê‖²
  /// over the whole trial (biased by noise in w, seed 001 sec. 3.3), offered for comparison.
  BasisEstimator estimator = BasisEstimator::kInstrumentalVariable;
  /// The structure IterativeTuner builds its model part with (the update itself takes the one of
  /// the controller it is given).
  MdiStructure structure = MdiStructure::kShifted;
};
/// @throws InvalidArgument("taps" | "we" | "wu" | "wdu").
void validate(const MdiSettings& settings);

struct MdiUpdate {
  Eigen::VectorXd theta_next;
  double condition_number = 0.0;  ///< of H scaled to unit diagonal
};

/// @throws InvalidArgument("theta" | "r" | "y" | "e") on size/sample-time mismatch;
///         ("reference") when H is singular (the reference does not excite the taps);
///         as apply_loop_inverse().
MdiUpdate mdi_update(const StateSpace& feedback, const MdiController& current, const Signal& r, const Signal& y, const Signal& e,
                     const MdiSettings& settings);

/// The same update with N × N lifted matrices (seed 003 eq. 1–2, 28): C_mb, the delays and
/// C(θ_i)^{-1} as Toeplitz matrices of impulse responses computed from the transfer-function
/// coefficients by power-series division, C^{-1} as the inverse of C's lifted matrix (so the
/// oracle needs a minimum-phase C_fb + C_ff). O(N³); for N ≤ 3000.
/// @throws InvalidArgument("r") for N > 3000; as mdi_update().
MdiUpdate mdi_update_lifted(const StateSpace& feedback, const MdiController& current, const Signal& r, const Signal& y,
                            const Signal& e, const MdiSettings& settings);

}  // namespace fftune
