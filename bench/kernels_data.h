#pragma once
// The data of the filtering and stable-inversion benchmarks (kernels_bench, kernels_peer,
// scaling): a 10th-order plant at 10 kHz — five lightly damped pole pairs (50 Hz … 2 kHz) and
// five zero pairs, one of them outside the unit circle (|z| = 1.3: two anticausal modes of the
// inverse) — and a two-sine input of N samples.
#include <cmath>
#include <complex>

#include "core/lti/zpk.h"
#include "core/signal/signal.h"

namespace fftune::bench {

constexpr double kKernelT = 1e-4;

inline const Zpk& kernel_plant() {
  static const Zpk p = [] {
    Eigen::VectorXcd zeros(10), poles(10);
    const double fz[5] = {80, 300, 700, 1500, 2500}, fp[5] = {50, 200, 500, 1000, 2000};
    for (int i = 0; i < 5; ++i) {
      const double rz = i == 2 ? 1.3 : 0.98, rp = 0.995 - 0.01 * i;
      zeros(2 * i) = std::polar(rz, 2 * M_PI * fz[i] * kKernelT);
      zeros(2 * i + 1) = std::conj(zeros(2 * i));
      poles(2 * i) = std::polar(rp, 2 * M_PI * fp[i] * kKernelT);
      poles(2 * i + 1) = std::conj(poles(2 * i));
    }
    return Zpk(zeros, poles, 1.0, TimeBase::discrete(kKernelT));
  }();
  return p;
}

inline Signal kernel_input(Eigen::Index N) {
  Eigen::VectorXd u(N);
  for (Eigen::Index k = 0; k < N; ++k) u(k) = std::sin(0.001 * static_cast<double>(k)) + 0.1 * std::sin(0.37 * static_cast<double>(k));
  return Signal(u, kKernelT);
}

}  // namespace fftune::bench
