// The phase panel of the axis Bode figure against a slow obvious oracle: the system's own
// response unwrapped along a linear grid fine enough that no step turns it by more than a few
// degrees.
#include "web/figures/bode_figure.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/lti/delay.h"
#include "core/lti/interconnect.h"
#include "core/lti/loop_analysis.h"
#include "tests/web/plot_test_support.h"

namespace fftune::figures {
namespace {

struct FinePhase {
  Eigen::VectorXd at_grid;  ///< the unwrapped phase at the given frequencies (°)
  double largest_step_deg = 0.0;
};

// Unwraps arg H along a linear grid of steps ≤ step_hz through every frequency of f, starting
// from `start_deg` (a branch of arg H(f₀)).
FinePhase fine_unwrapped_phase(const StateSpace& sys, const Eigen::VectorXd& f, double start_deg, double step_hz) {
  std::vector<double> grid{f(0)};
  std::vector<std::size_t> at{0};
  for (Eigen::Index i = 1; i < f.size(); ++i) {
    const int steps = std::max(1, static_cast<int>(std::ceil((f(i) - f(i - 1)) / step_hz)));
    for (int s = 1; s <= steps; ++s) grid.push_back(f(i - 1) + (f(i) - f(i - 1)) * s / steps);
    at.push_back(grid.size() - 1);
  }
  const Eigen::VectorXcd h = sys.frequency_response_siso(Eigen::Map<const Eigen::VectorXd>(grid.data(), static_cast<Eigen::Index>(grid.size())));
  const auto deg = [](std::complex<double> z) { return std::arg(z) * 180.0 / std::numbers::pi; };
  std::vector<double> phase{start_deg};
  FinePhase out;
  for (Eigen::Index j = 1; j < h.size(); ++j) {
    double step = deg(h(j)) - deg(h(j - 1));
    step -= 360.0 * std::round(step / 360.0);
    out.largest_step_deg = std::max(out.largest_step_deg, std::abs(step));
    phase.push_back(phase.back() + step);
  }
  out.at_grid.resize(f.size());
  for (std::size_t i = 0; i < at.size(); ++i) out.at_grid(static_cast<Eigen::Index>(i)) = phase[at[i]];
  return out;
}

// dai-double-mass behind 190 samples (38 ms at 5 kHz): the delay turns the phase by 360° every
// 1/(kT) = 26.3 Hz, and the 1 200-point log grid's step passes half of that above ≈ 1.4 kHz.
TEST(BodeFigure, ALongDelayIsUnwrappedWithoutAliasingUpToNyquist) {
  AxisModel axis = dai_double_mass();
  const int k = 190;
  const double T = axis.sample_time_s;
  axis.plant = series(delay_chain(k, 1, axis.plant.time_base()), axis.plant);
  const plot::Figure fig = bode_figure(axis, {}, {});
  ASSERT_EQ(fig.panels.size(), 3u);
  const plot::Panel& phase = fig.panels[2];
  ASSERT_EQ(phase.series.size(), 3u);
  const Eigen::VectorXd& f = phase.series[0].x;
  ASSERT_GT(f.size(), 2);
  // The case: the plotted points alone are too far apart to unwrap the delay.
  EXPECT_GT(f(f.size() - 1) - f(f.size() - 2), 1.0 / (2.0 * k * T));
  // ∠P starts on the double integrator's branch (−180°, less the delay's 360° f₀ k T).
  EXPECT_NEAR(phase.series[0].y(0), -180.0 - 360.0 * f(0) * k * T, 1.0);

  const LoopSystems loops = loop_systems(axis.plant, axis.feedback);
  const std::array<const StateSpace*, 3> systems{&axis.plant, &axis.feedback, &loops.loop};
  const std::array<const char*, 3> labels{"∠P", "∠K", "∠L"};
  for (std::size_t s = 0; s < systems.size(); ++s) {
    SCOPED_TRACE(labels[s]);
    const Eigen::VectorXd& plotted = phase.series[s].y;
    EXPECT_EQ(phase.series[s].label, labels[s]);
    const FinePhase oracle = fine_unwrapped_phase(*systems[s], f, plotted(0), 0.25);
    ASSERT_LT(oracle.largest_step_deg, 45.0) << "the oracle's grid is too coarse";
    EXPECT_LT((plotted - oracle.at_grid).cwiseAbs().maxCoeff(), 1e-4);
  }
  plot::test::write_artifact("bode_delay_190_samples.png", plot::render_png(fig));
  // At Nyquist the delay alone has turned the phase by 360° · 0.999 · k / 2 ≈ −34 000°.
  EXPECT_LT(phase.series[0].y(f.size() - 1), -0.99 * 180.0 * k);
}

}  // namespace
}  // namespace fftune::figures
