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

  const Zpk& causal() const noexcept { return causal_; }
  int preview_steps() const noexcept { return preview_steps_; }
  const StateSpace& realization() const noexcept { return realization_; }

  /// F(e^{j2πfT}) at the given frequencies (Hz), including the e^{j2πfTp} of the preview.
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;
  /// y[k] = (G u)[k + p] for each channel of u (zero initial state; zero beyond the end).
  /// @throws InvalidArgument("signal") on a sample-time mismatch.
  Signal apply(const Signal& u) const;
  /// True iff G is stable (then F is a bounded operator).
  bool is_stable() const { return causal_.is_stable(); }

 private:
  Zpk causal_;
  int preview_steps_;
  StateSpace realization_;
};

}  // namespace fftune
