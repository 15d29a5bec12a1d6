#include "core/ilc/wigner_ville.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <unsupported/Eigen/FFT>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/signal/analytic.h"

namespace fftune {
namespace {

// The analytic signal of x extended as wigner_ville states: z(k) for k = −2 N_W … N − 1 + 2 N_W.
Eigen::VectorXcd extended_analytic_signal(const Eigen::Ref<const Eigen::VectorXd>& x, int window, double min_frequency_cycles_per_sample) {
  const Eigen::Index N = x.size(), P = 2 * window;
  Eigen::VectorXd ext(N + 2 * P);
  ext.segment(P, N) = x;
  for (Eigen::Index d = 1; d <= P; ++d) {
    // Held for N_W samples, then a raised-cosine taper to zero over N_W more.
    const double w = d <= window ? 1.0 : 0.5 * (1.0 + std::cos(std::numbers::pi * static_cast<double>(d - window) / window));
    ext(P - d) = w * x(0);
    ext(P + N - 1 + d) = w * x(N - 1);
  }
  return analytic_signal(ext, min_frequency_cycles_per_sample);
}

}  // namespace

WignerVille wigner_ville(const Signal& e, int window, Eigen::Index channel, double min_frequency_hz) {
  const Eigen::Index N = e.length();
  FFTUNE_CHECK_ARG(channel >= 0 && channel < e.channels(), "channel", "out of range");
  FFTUNE_CHECK_ARG(window >= 1 && window <= 4096 && 2 * window + 1 <= N, "window",
                   "N_W must be 1 … 4096 and 2 N_W + 1 ≤ the trial length (" + std::to_string(N) + "), got " + std::to_string(window));
  const double T = e.sample_time_s();
  FFTUNE_CHECK_ARG(min_frequency_hz >= 0 && min_frequency_hz < 0.5 / T, "min_frequency_hz",
                   "must be in [0, " + format_number(0.5 / T) + ") Hz, got " + format_number(min_frequency_hz));
  int M = 1;
  while (M < 2 * window + 1) M <<= 1;
  WignerVille out;
  out.times_s = e.times_s();
  out.frequencies_hz = Eigen::VectorXd::LinSpaced(M, 0.0, static_cast<double>(M - 1)) / (2.0 * M * T);
  out.values.resize(M, N);
  // z over k = −2 N_W … N − 1 + 2 N_W, stored from index 0.
  const Eigen::VectorXcd z = extended_analytic_signal(e.samples().col(channel), window, min_frequency_hz * T);
  const Eigen::Index P = 2 * window;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> lag(static_cast<std::size_t>(M)), spectrum;
  for (Eigen::Index k = 0; k < N; ++k) {
    std::fill(lag.begin(), lag.end(), std::complex<double>(0.0));
    // g(τ) = z(k+τ) z*(k−τ), placed circularly: τ ≥ 0 at τ, τ < 0 at M + τ; g(−τ) = g(τ)*.
    for (int tau = -window; tau <= window; ++tau) {
      lag[static_cast<std::size_t>(tau >= 0 ? tau : M + tau)] = z(P + k + tau) * std::conj(z(P + k - tau));
    }
    fft.fwd(spectrum, lag);
    for (int m = 0; m < M; ++m) out.values(m, k) = spectrum[static_cast<std::size_t>(m)].real() / std::numbers::pi;
  }
  return out;
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

}  // namespace

std::vector<DetectedSegment> detect_alpha_segments(const Signal& e, int window, const SegmentDetection& rule) {
  const double T = e.sample_time_s();
  FFTUNE_CHECK_ARG(rule.lti_bandwidth_hz > 0 && rule.lti_bandwidth_hz < 0.5 / T, "lti_bandwidth_hz",
                   "must be in (0, " + format_number(0.5 / T) + ") Hz");
  FFTUNE_CHECK_ARG(rule.smoothing_samples >= 1, "smoothing_samples", "must be ≥ 1, got " + std::to_string(rule.smoothing_samples));
  std::vector<DetectedSegment> all;
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    const double edge_hz = rule.lti_bandwidth_hz;
    const WignerVille w = wigner_ville(e, window, c, edge_hz);
    const Eigen::Index M = w.frequencies_hz.size(), N = w.times_s.size();
    const double df = w.frequencies_hz(1) - w.frequencies_hz(0);
    Eigen::Index m0 = 0;
    while (m0 < M && w.frequencies_hz(m0) <= edge_hz) ++m0;
    std::vector<double> energy(static_cast<std::size_t>(N), 0.0);
    for (Eigen::Index k = 0; k < N; ++k) {
      double s = 0.0;
      for (Eigen::Index m = m0; m < M; ++m) s += w.values(m, k);
      energy[static_cast<std::size_t>(k)] = s * df;
    }
    if (rule.smoothing_samples > 1) {
      // Centred moving average over the smoothing window (truncated at the ends).
      const Eigen::Index h = rule.smoothing_samples / 2;
      std::vector<double> raw = energy;
      for (Eigen::Index k = 0; k < N; ++k) {
        const Eigen::Index a = std::max<Eigen::Index>(0, k - h), b = std::min<Eigen::Index>(N - 1, k - h + rule.smoothing_samples - 1);
        double s = 0.0;
        for (Eigen::Index j = a; j <= b; ++j) s += raw[static_cast<std::size_t>(j)];
        energy[static_cast<std::size_t>(k)] = s / static_cast<double>(b - a + 1);
      }
    }
    const double med = median(energy);
    std::vector<double> dev(energy.size());
    for (std::size_t i = 0; i < energy.size(); ++i) dev[i] = std::abs(energy[i] - med);
    const double mad = median(dev);
    const double emax = *std::max_element(energy.begin(), energy.end());
    const double threshold = std::max(med + rule.mad_factor * 1.4826 * mad, rule.min_fraction * emax);
    if (!(emax > 0.0)) continue;
    const Eigen::Index gap = static_cast<Eigen::Index>(std::ceil(rule.merge_gap_s / T));
    Eigen::Index k = 0;
    while (k < N) {
      if (energy[static_cast<std::size_t>(k)] <= threshold) {
        ++k;
        continue;
      }
      Eigen::Index start = k, end = k, last_above = k;
      while (end + 1 < N && end + 1 - last_above <= gap) {
        ++end;
        if (energy[static_cast<std::size_t>(end)] > threshold) last_above = end;
      }
      end = last_above;
      Eigen::Index peak = start;
      for (Eigen::Index j = start; j <= end; ++j) {
        if (energy[static_cast<std::size_t>(j)] > energy[static_cast<std::size_t>(peak)]) peak = j;
      }
      double column_max = 0.0;
      Eigen::Index m_peak = m0;
      for (Eigen::Index m = m0; m < M; ++m) {
        if (w.values(m, peak) > column_max) {
          column_max = w.values(m, peak);
          m_peak = m;
        }
      }
      double f_top = edge_hz;
      for (Eigen::Index m = M - 1; m >= m0; --m) {
        if (w.values(m, peak) > rule.frequency_fraction * column_max) {
          f_top = w.frequencies_hz(m);
          break;
        }
      }
      all.push_back({static_cast<double>(peak) * T, static_cast<double>(start) * T, static_cast<double>(end) * T, f_top,
                     {static_cast<int>(c)}, w.frequencies_hz(std::min(m_peak, M - 1)), energy[static_cast<std::size_t>(peak)]});
      k = end + 1;
    }
  }
  // Merge across channels: sort by start, join overlapping (within the gap).
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
  std::vector<DetectedSegment> merged;
  std::vector<int> parts;  // per merged segment: how many channel segments it holds
  for (const DetectedSegment& s : all) {
    if (!merged.empty() && s.start_s <= merged.back().end_s + rule.merge_gap_s) {
      DetectedSegment& m = merged.back();
      m.end_s = std::max(m.end_s, s.end_s);
      m.frequency_hz = std::max(m.frequency_hz, s.frequency_hz);
      if (s.energy > m.energy) {
        m.energy = s.energy;
        m.peak_frequency_hz = s.peak_frequency_hz;
      }
      for (int ch : s.channels) {
        if (std::find(m.channels.begin(), m.channels.end(), ch) == m.channels.end()) m.channels.push_back(ch);
      }
      // The mean of the parts' peak times.
      const int n = ++parts.back();
      m.time_s += (s.time_s - m.time_s) / n;
    } else {
      merged.push_back(s);
      parts.push_back(1);
    }
  }
  return merged;
}

}  // namespace fftune
