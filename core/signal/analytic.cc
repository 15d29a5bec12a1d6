#include "core/signal/analytic.h"

#include <cmath>
#include <complex>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

Eigen::VectorXcd analytic_signal(const Eigen::Ref<const Eigen::VectorXd>& x, double min_frequency_cycles_per_sample) {
  const Eigen::Index N = x.size();
  FFTUNE_CHECK_ARG(N > 0 && x.allFinite(), "x", "must be non-empty and finite (N = " + std::to_string(N) + ")");
  FFTUNE_CHECK_ARG(min_frequency_cycles_per_sample >= 0.0 && min_frequency_cycles_per_sample < 0.5, "min_frequency_cycles_per_sample",
                   "must be in [0, 0.5), got " + format_number(min_frequency_cycles_per_sample));
  std::size_t L = 2;
  while (L < 2 * static_cast<std::size_t>(N)) L <<= 1;
  std::vector<std::complex<double>> padded(L, 0.0), spectrum, z;
  for (Eigen::Index k = 0; k < N; ++k) padded[static_cast<std::size_t>(k)] = x(k);
  Eigen::FFT<double> fft;
  fft.fwd(spectrum, padded);
  for (std::size_t m = 1; m < L / 2; ++m) spectrum[m] *= 2.0;
  for (std::size_t m = L / 2 + 1; m < L; ++m) spectrum[m] = 0.0;
  if (min_frequency_cycles_per_sample > 0.0) {
    for (std::size_t m = 0; m <= L / 2 && static_cast<double>(m) <= min_frequency_cycles_per_sample * static_cast<double>(L); ++m) spectrum[m] = 0.0;
  }
  fft.inv(z, spectrum);
  Eigen::VectorXcd out(N);
  for (Eigen::Index k = 0; k < N; ++k) out(k) = z[static_cast<std::size_t>(k)];
  return out;
}

}  // namespace fftune
