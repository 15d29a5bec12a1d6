#pragma once
/// @file
/// Feedforward controllers as values (DESIGN.md "controller"): each kind turns any reference of
/// its axis's sample time into u_ff — what makes a tuned controller worth more than an ILC
/// signal, which fits one reference only.
///
/// Kinds (SISO: channel 0 of the reference):
///  - "basis":        u_ff = Σ_t θ_t d^{(t)} with the planned derivatives (seed 000 eq. 13–14);
///  - "iv_basis":     u_ff = Σ_t θ_t ψ_t(z^{-1}) r, the causal backward-difference basis of seed
///                    001 eq. 6 (what IV tuning and polynomial-basis tuning produce);
///  - "basis+deltaf": "basis" plus ΔF(z) applied to the planned snap or acceleration (seed 000
///                    sec. V-B, VII);
///  - "mdi":          C_db(θ) C_mb r, seed 003 eq. 19–20;
///  - "zpetc", "zmetc", "nmpzitc": the approximate model inverses of the nominal plant applied to
///                    the position (non-causal, preview);
///  - "ilc_signal":   a stored learned signal, for comparison; it applies only to a reference of
///                    its own length (it is not a controller of other references).
#include <Eigen/Core>
#include <optional>
#include <string>

#include "core/ff/basis.h"
#include "core/ff/deltaf.h"
#include "core/ff/mdi.h"
#include "core/signal/preview_filter.h"
#include "core/signal/signal.h"
#include "core/trajectory/reference.h"

namespace fftune {

class FeedforwardController {
 public:
  /// @throws InvalidArgument("coefficients") unless one finite coefficient per term; as
  ///         validate(BasisSpec).
  static FeedforwardController basis(const BasisSpec& spec, const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                                     double sample_time_s);
  /// The planned-derivative basis plus ΔF. @throws InvalidArgument("deltaf") on a sample-time
  ///         mismatch or an unstable ΔF; as basis().
  static FeedforwardController basis_deltaf(const BasisSpec& spec, const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                                            DeltaFModel deltaf);
  /// @throws as basis(); InvalidArgument("terms") for a kPlanned spec.
  static FeedforwardController iv_basis(const std::vector<BasisTerm>& terms, const Eigen::Ref<const Eigen::VectorXd>& theta,
                                        double sample_time_s);
  static FeedforwardController mdi(MdiController controller);
  /// kind: "zpetc" | "zmetc" | "nmpzitc". @throws InvalidArgument("kind") otherwise.
  static FeedforwardController model_inverse(const std::string& kind, PreviewFilter filter);
  /// @throws InvalidArgument("signal") unless one finite channel.
  static FeedforwardController ilc_signal(Signal u_ff);

  const std::string& kind() const noexcept { return kind_; }
  double sample_time_s() const noexcept { return sample_time_s_; }

  /// u_ff for the reference (one channel, N samples, like the reference). ΔF's z^d and a model
  /// inverse's z^p run on over the last samples on the reference held after its end (not on
  /// zeros), as the streaming form of the C export does (core/ff/streaming_form.h); that form
  /// runs IIR parts as second-order sections of the factored form, this one in state space or
  /// direct form, so the two agree to rounding (controller_export_test measures it).
  /// @throws InvalidArgument("reference") for another sample time (both named in the message),
  ///         more than one channel, or — for "ilc_signal" — another length.
  Signal feedforward(const Reference& reference) const;

  /// False for "ilc_signal" (not an LTI operator on r).
  bool has_frequency_response() const noexcept { return kind_ != "ilc_signal"; }
  /// The operator r → u_ff at e^{j2πfT}, e.g. to compare with the plant inverse in a Bode plot
  /// (seed 000 Fig. 10, seed 003 Fig. 5/13). The planned derivatives are forward differences,
  /// ((z − 1)/T)^t, the ψ_t backward ones, ((1 − z^{-1})/T)^t.
  /// @throws InvalidArgument("kind") for "ilc_signal".
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;

  // The parts (present as the kind has them).
  const BasisSpec& basis_spec() const noexcept { return spec_; }
  const Eigen::VectorXd& coefficients() const noexcept { return coefficients_; }
  const std::optional<DeltaFModel>& deltaf() const noexcept { return deltaf_; }
  const std::optional<MdiController>& mdi_part() const noexcept { return mdi_; }
  const std::optional<PreviewFilter>& inverse() const noexcept { return inverse_; }
  const std::optional<Signal>& signal() const noexcept { return signal_; }

 private:
  FeedforwardController(std::string kind, double sample_time_s) : kind_(std::move(kind)), sample_time_s_(sample_time_s) {}

  std::string kind_;
  double sample_time_s_;
  BasisSpec spec_;
  Eigen::VectorXd coefficients_;
  std::optional<DeltaFModel> deltaf_;
  std::optional<MdiController> mdi_;
  std::optional<PreviewFilter> inverse_;
  std::optional<Signal> signal_;
};

}  // namespace fftune
