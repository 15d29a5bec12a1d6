#pragma once
/// @file
/// Non-causal rational filters F(z) = z^p · G(z) with G causal (proper) and p ≥ 0 samples of
/// preview — the form of every model-based feedforward filter (ZPETC, ZMETC, NMPZITC, and
/// seed 000's ΔF(z) = z^d B(z)/A(z)). Applied to a whole known signal: filter causally with G,
/// then shift forward by p. The preview is not a problem because references are known in
/// advance (seed 000 Remark 1).

#include <Eigen/Core>

#include "core/lti/state_space.h"
#include "core/lti/zpk.h"
#include "core/signal/signal.h"

namespace fftune {

/// F(z) = z^p G(z).
class PreviewFilter {
 public:
  /// @param causal G(z), discrete, proper (#zeros ≤ #poles).
  /// @param preview_steps p ≥ 0.
  /// @throws InvalidArgument("causal") if G is continuous or improper; ("preview_steps") if p < 0.
  PreviewFilter(Zpk causal, int preview_steps);
  /// G(z) in state space — the compute path (inversion/approximate_inverse.h): apply(),
  /// frequency_response() and is_stable() use this realization; causal() is G's factored form
  /// for display only, with factored_form_error() its relative error (lti/conversions.h
  /// factored_form; above 1e-6 it is approximate).
  /// @throws InvalidArgument("causal") if G is continuous or not SISO; ("preview_steps") if p < 0.
  PreviewFilter(StateSpace causal, int preview_steps);

  /// G's factored form: exact for a filter built from one; for display when built from a state space.
  const Zpk& causal() const noexcept { return causal_; }
  /// Relative error of causal() against the realization (0 when built from a zpk).
  double factored_form_error() const noexcept { return factored_form_error_; }
  int preview_steps() const noexcept { return preview_steps_; }
  const StateSpace& realization() const noexcept { return realization_; }

  /// F(e^{j2πfT}) at the given frequencies (Hz), including the e^{j2πfTp} of the preview.
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;
  /// y[k] = (G u)[k + p] for each channel of u (zero initial state). The last p samples need u
  /// beyond its end: kZero leaves them zero; kHoldLast takes u as held at its last value —
  /// a reference position or a control signal that ends at rest away from zero, where zeros
  /// there drop the output for the last p samples (a static-gain plant's feedforward falling to
  /// 0 at the end; a double integrator's inverse differentiating the step twice) — and is
  /// exact for that extension: u extended by p samples, filtered causally, shifted.
  /// @throws InvalidArgument("signal") on a sample-time mismatch.
  Signal apply(const Signal& u, SignalExtension extension = SignalExtension::kZero) const;
  /// True iff G is stable (then F is a bounded operator).
  bool is_stable() const noexcept { return stable_; }

 private:
  Zpk causal_;
  int preview_steps_;
  StateSpace realization_;
  bool from_zpk_;
  bool stable_;
  double factored_form_error_ = 0.0;
};

}  // namespace fftune
