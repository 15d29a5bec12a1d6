#pragma once
/// @file
/// Q-filters of first-order ILC (seed 002 sec. IV-B and V-A): the zero-phase Gaussian FIR of
/// eq. 14–15, the symmetric FIR λ = h(k) * h(−k) built from a causal filter, "no Q", and the
/// time-varying Gaussian whose bandwidth follows a profile Ω(k). All are zero-phase (symmetric
/// taps), applied offline to whole trials, channel by channel ("Q(z) I_{n×n}", eq. 3).
///
/// Ends of the trial: a centred FIR needs samples before k = 0 and after k = N − 1. Q renormalizes
/// there — it uses only the taps that fall inside the trial, rescaled to the full tap sum — so a
/// constant passes unchanged up to the ends and Q never tapers the learned signal towards zero
/// (zero padding would). Away from the ends (N_Q samples) both are the same.

#include <Eigen/Core>
#include <string>

#include "core/lti/transfer_function.h"
#include "core/signal/signal.h"

namespace fftune {

/// A zero-phase Q-filter, LTI (one tap vector) or LTV (one tap vector per sample).
class QFilter {
 public:
  /// Q = 1.
  static QFilter none();
  /// Seed 002 eq. 15: λ_i = exp(−i²(2πΩ)²/(S² ln 4)) / Σ_r exp(−r²(2πΩ)²/(S² ln 4)),
  /// i = −N_Q … N_Q, S = 1/T. Its −3 dB point is Ω in the limit of a long support and Ω ≪ S (the
  /// continuous Gaussian's transform is exp(−ω²/(4a)), 1/√2 at Ω); support_samples should cover
  /// ≥ 3 standard deviations, σ = 0.1325·S/Ω samples (half_power_hz() reports the actual −3 dB).
  /// @throws InvalidArgument("bandwidth_hz") unless 0 < Ω ≤ S/2; ("support") unless 1 ≤ N_Q ≤ 10⁵.
  static QFilter gaussian(double bandwidth_hz, int support, double sample_time_s);
  /// λ = h(k) * h(−k) with h(k), k = 0 … N_Q, the truncated impulse response of the causal
  /// filter h (seed 002 sec. IV-B-1); |Q| = |H|² (up to truncation), zero phase. Normalized to
  /// unit DC gain. @throws InvalidArgument("filter") if h is not discrete, not causal, or has
  /// zero DC gain.
  static QFilter from_causal(const TransferFunction& h, int support);
  /// from_causal of a Butterworth low-pass of the given order whose cut-off is placed so that
  /// Q = |H|² has its −3 dB point at bandwidth_hz (|H(Ω)|² = 1/√2); bilinear transform with
  /// pre-warping.
  static QFilter butterworth(double bandwidth_hz, int order, int support, double sample_time_s);
  /// Time-varying Gaussian: at sample k the taps of gaussian(Ω(k), support) (seed 002 sec. V-A).
  /// @throws InvalidArgument("profile") if a value is ≤ 0 or above the Nyquist frequency.
  static QFilter gaussian_ltv(const Eigen::Ref<const Eigen::VectorXd>& bandwidth_hz_per_sample, int support,
                              double sample_time_s);

  /// Filters each channel (renormalized ends, see above). An LTV filter needs
  /// u.length() == its profile length. @throws InvalidArgument("signal").
  Signal apply(const Signal& u) const;

  bool is_time_varying() const noexcept { return taps_.cols() > 1; }
  int support() const noexcept { return static_cast<int>(taps_.rows() / 2); }
  /// Taps λ_{−N_Q} … λ_{N_Q} (LTI), or the taps at sample k (LTV).
  Eigen::VectorXd taps(Eigen::Index k = 0) const;
  /// Q(e^{j2πfT}) = Σ λ_i e^{−j2πfTi} (real); for LTV, the frozen filter at sample k.
  Eigen::VectorXd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz, Eigen::Index k = 0) const;
  /// The frequency where |Q| first falls to 1/√2 (bisection on the response); +inf for Q = 1.
  double half_power_hz(Eigen::Index k = 0) const;
  double sample_time_s() const noexcept { return sample_time_s_; }
  /// "none", "gaussian", "causal", "gaussian_ltv".
  const std::string& kind() const noexcept { return kind_; }

 private:
  QFilter(Eigen::MatrixXd taps, double sample_time_s, std::string kind)
      : taps_(std::move(taps)), sample_time_s_(sample_time_s), kind_(std::move(kind)) {}
  Eigen::MatrixXd taps_;  // (2 N_Q + 1) × 1 (LTI) or × N (LTV)
  double sample_time_s_;
  std::string kind_;
};

/// Gaussian taps of eq. 15 (normalized to sum 1).
Eigen::VectorXd gaussian_taps(double bandwidth_hz, int support, double sample_time_s);

}  // namespace fftune
