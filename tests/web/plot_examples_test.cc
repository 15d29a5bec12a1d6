// The example figures of docs/plotting.md, written to FFTUNE_TEST_OUTPUT_DIR/plot/ so that they can be
// looked at, plus the render-time measurement of a 100 000-point figure (logged, not asserted).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <random>

#include "tests/web/plot_test_support.h"
#include "web/plot/plot.h"

namespace fftune::plot {
namespace {

using cd = std::complex<double>;
using test::count_non_white;
using test::decode;
using test::linspace;
using test::logspace;
using test::write_artifact;

constexpr double kPi = std::numbers::pi;

// Double integrator with an anti-resonance/resonance pair (a stage with a flexible mode):
//   P(s) = 1/(m s²) · (s²/ωa² + 2ζa s/ωa + 1)/(s²/ωr² + 2ζr s/ωr + 1)  [m/N]
cd plant(double f_hz) {
  const cd s(0.0, 2.0 * kPi * f_hz);
  const double m = 5.0;
  const double wa = 2.0 * kPi * 520.0;
  const double wr = 2.0 * kPi * 700.0;
  const double za = 0.03;
  const double zr = 0.02;
  return 1.0 / (m * s * s) * (s * s / (wa * wa) + 2.0 * za * s / wa + 1.0) / (s * s / (wr * wr) + 2.0 * zr * s / wr + 1.0);
}

// PI + lead + first-order roll-off around a 176 Hz target crossover; gain k set so |L(j2π·176)| = 1.
cd controller_shape(double f_hz) {
  const cd s(0.0, 2.0 * kPi * f_hz);
  const double wc = 2.0 * kPi * 176.0;
  return (s + wc / 8.0) / s * (1.0 + s / (wc / 3.0)) / (1.0 + s / (3.0 * wc)) / (1.0 + s / (6.0 * wc));
}

double unwrap_deg(double deg, double previous) {
  while (deg - previous > 180.0) deg -= 360.0;
  while (deg - previous < -180.0) deg += 360.0;
  return deg;
}

Figure bode_figure(int w, int h) {
  const Eigen::Index n = 1500;
  const Eigen::VectorXd f = logspace(0.0, std::log10(5000.0), n);
  const double k = 1.0 / std::abs(plant(176.0) * controller_shape(176.0));
  Eigen::VectorXd p_db(n), l_db(n), p_deg(n), l_deg(n);
  double crossover = std::nan("");
  for (Eigen::Index i = 0; i < n; ++i) {
    const cd p = plant(f[i]);
    const cd l = p * k * controller_shape(f[i]);
    p_db[i] = 20.0 * std::log10(std::abs(p));
    l_db[i] = 20.0 * std::log10(std::abs(l));
    p_deg[i] = std::arg(p) * 180.0 / kPi;
    l_deg[i] = std::arg(l) * 180.0 / kPi;
    if (i == 0) {
      p_deg[i] -= 360.0 * std::round((p_deg[i] + 180.0) / 360.0);  // −180° branch of a double integrator
      l_deg[i] -= 360.0 * std::round((l_deg[i] + 180.0) / 360.0);
    } else {
      p_deg[i] = unwrap_deg(p_deg[i], p_deg[i - 1]);
      l_deg[i] = unwrap_deg(l_deg[i], l_deg[i - 1]);
      if (std::isnan(crossover) && l_db[i - 1] >= 0.0 && l_db[i] < 0.0)
        crossover = f[i - 1] * std::pow(f[i] / f[i - 1], l_db[i - 1] / (l_db[i - 1] - l_db[i]));
    }
  }
  Figure fig;
  fig.width_px = w;
  fig.height_px = h;
  fig.title = "Stage with flexible mode: plant and open loop";
  fig.share_x = true;
  fig.height_ratios = {1.3, 1.0};
  Panel mag;
  mag.x_scale = Scale::log10;
  mag.x_label = "frequency (Hz)";
  mag.y_label = "magnitude (dB)";
  mag.series.push_back({"P (dB re 1 m/N)", f, p_db, method_color("plant"), LineStyle::solid, 1.5, false});
  mag.series.push_back({"L = P C", f, l_db, method_color("loop"), LineStyle::solid, 2.0, false});
  Panel phase = mag;
  phase.series.clear();
  phase.y_label = "phase (°)";
  phase.series.push_back({"P", f, p_deg, method_color("plant"), LineStyle::solid, 1.5, false});
  phase.series.push_back({"L", f, l_deg, method_color("loop"), LineStyle::solid, 2.0, false});
  phase.legend = LegendPlacement::hidden;  // same curves as above
  char text[64];
  std::snprintf(text, sizeof text, "crossover %.0f Hz", crossover);
  Marker fc;
  fc.value = crossover;
  fc.label = text;
  mag.markers.push_back(fc);
  fc.label.clear();
  phase.markers.push_back(fc);
  Marker zero_db;
  zero_db.orientation = Orientation::horizontal;
  zero_db.value = 0.0;
  zero_db.style = LineStyle::solid;
  zero_db.color = rgb(0x808080);
  zero_db.line_width = 0.8;
  mag.markers.push_back(zero_db);
  Marker m180 = zero_db;
  m180.value = -180.0;
  m180.label = "−180°";
  phase.markers.push_back(m180);
  fig.panels = {mag, phase};
  return fig;
}

// Smooth 0 → d → 0 move: cosine-blended position steps (a stand-in for a 4th-order profile).
double blend(double t, double t0, double duration) {
  const double u = std::clamp((t - t0) / duration, 0.0, 1.0);
  return u - std::sin(2.0 * kPi * u) / (2.0 * kPi);
}

Figure tracking_figure() {
  const double ts = 2e-4;
  const Eigen::Index n = 3000;
  const Eigen::VectorXd t = linspace(0.0, (n - 1) * ts, n);
  Eigen::VectorXd r(n), e(n);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.03);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ti = t[i];
    r[i] = 10.0 * (blend(ti, 0.05, 0.2) - blend(ti, 0.35, 0.2));  // mm
    // acceleration-proportional error plus the ringing of a lightly damped 180 Hz loop mode
    auto acc = [](double u, double t0) {
      const double v = (u - t0) / 0.2;
      return v >= 0.0 && v <= 1.0 ? std::sin(2.0 * kPi * v) : 0.0;
    };
    double ring = 0.0;
    for (double t0 : {0.05, 0.25, 0.35, 0.55})
      if (ti > t0) ring += std::exp(-(ti - t0) * 40.0) * std::sin(2.0 * kPi * 180.0 * (ti - t0));
    e[i] = 0.6 * (acc(ti, 0.05) - acc(ti, 0.35)) + 0.35 * ring + noise(rng);  // µm
  }
  const int window = 100;
  Eigen::VectorXd ma(n), msd(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index a = std::max<Eigen::Index>(0, i - window / 2);
    const Eigen::Index b = std::min<Eigen::Index>(n, i + window / 2);
    const Eigen::VectorXd seg = e.segment(a, b - a);
    ma[i] = seg.mean();
    msd[i] = std::sqrt((seg.array() - ma[i]).square().mean());
  }
  Figure fig;
  fig.title = "Tracking error, feedback only";
  fig.share_x = true;
  fig.height_ratios = {1.0, 2.0};
  Panel ref;
  ref.y_label = "position (mm)";
  ref.x_label = "time (s)";
  ref.series.push_back({"reference", t, r, method_color("reference"), LineStyle::solid, 1.5, false});
  ref.legend = LegendPlacement::hidden;
  Panel err;
  err.y_label = "error (µm)";
  err.x_label = "time (s)";
  err.bands.push_back({"MA ± MSD (20 ms)", t, ma - msd, ma + msd, method_color("feedback"), 0.3});
  err.series.push_back({"e", t, e, method_color("basis"), LineStyle::solid, 1.0, false});
  err.series.push_back({"MA", t, ma, method_color("sensitivity"), LineStyle::solid, 1.5, false});
  fig.panels = {ref, err};
  return fig;
}

Figure convergence_figure() {
  const Eigen::Index n = 16;
  const Eigen::VectorXd it = linspace(0.0, n - 1.0, n);
  auto geometric = [&](double e0, double floor, double rho) {
    Eigen::VectorXd v(n);
    for (Eigen::Index k = 0; k < n; ++k) v[k] = floor + (e0 - floor) * std::pow(rho, static_cast<double>(k));
    return v;
  };
  Figure fig;
  fig.title = "Learning convergence on the 4th-order reference";
  Panel p;
  p.x_label = "iteration";
  p.y_label = "RMS error (m)";
  p.y_scale = Scale::log10;
  p.series.push_back({"feedback", it, Eigen::VectorXd::Constant(n, 2.1e-6), method_color("feedback"), LineStyle::dashed, 1.5, false});
  p.series.push_back({"basis", it, Eigen::VectorXd::Constant(n, 1.6e-7), method_color("basis"), LineStyle::dashed, 1.5, false});
  p.series.push_back({"ilc", it, geometric(2.1e-6, 6e-9, 0.55), method_color("ilc"), LineStyle::solid, 1.5, true});
  p.series.push_back({"noilc", it, geometric(2.1e-6, 3e-9, 0.40), method_color("noilc"), LineStyle::solid, 1.5, true});
  p.series.push_back({"zpetc", it, geometric(2.1e-6, 2.5e-8, 0.62), method_color("zpetc"), LineStyle::solid, 1.5, true});
  fig.panels = {p};
  return fig;
}

Figure heat_map_figure() {
  const int nt = 240;
  const int nf = 160;
  HeatMap h;
  h.x_range = Limits{0.0, 0.6};
  h.y_range = Limits{0.0, 2500.0};
  h.values = Eigen::MatrixXd(nf, nt);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (int j = 0; j < nt; ++j) {
    const double t = (j + 0.5) * 0.6 / nt;
    for (int i = 0; i < nf; ++i) {
      const double f = (i + 0.5) * 2500.0 / nf;
      double energy = 1e-6;
      for (double t0 : {0.05, 0.25, 0.35, 0.55}) {  // 180 Hz ringing after each jerk phase
        const double dt = t - t0;
        if (dt > -0.005) energy += std::exp(-std::max(dt, 0.0) * 60.0) * std::exp(-std::pow((f - 180.0) / 40.0, 2));
      }
      energy += 0.05 * std::exp(-std::pow((f - 700.0) / 25.0, 2)) * (t > 0.05 && t < 0.25 ? 1.0 : 0.1);  // resonance
      h.values(i, j) = 10.0 * std::log10(energy) + noise(rng);
    }
  }
  h.color_limits = Limits{-60.0, 0.0};
  h.color_label = "|W| (dB re 1 µm²)";
  h.color_map = ColorMap::viridis;
  Panel p;
  p.title = "Wigner–Ville distribution of e with α-segments";
  p.x_label = "time (s)";
  p.y_label = "frequency (Hz)";
  p.heat_map = h;
  int k = 1;
  for (double t0 : {0.05, 0.25, 0.35, 0.55}) {
    Rectangle r;
    r.x = Limits{t0 - 0.005, t0 + 0.04};
    r.y = Limits{80.0, 300.0};
    r.label = "α" + std::string(k == 1 ? "₁" : k == 2 ? "₂" : k == 3 ? "₃" : "₄");
    p.rectangles.push_back(r);
    ++k;
  }
  Marker crossover;
  crossover.orientation = Orientation::horizontal;
  crossover.value = 176.0;
  crossover.label = "crossover 176 Hz";
  crossover.color = rgb(0xFFFFFF);
  crossover.style = LineStyle::dotted;
  p.markers.push_back(crossover);
  Figure fig;
  fig.panels = {p};
  return fig;
}

void check_and_write(const Figure& fig, const std::string& name) {
  const std::vector<unsigned char> png = render_png(fig);
  const auto path = write_artifact(name, png);
  const cv::Mat img = decode(png);
  EXPECT_EQ(img.cols, fig.width_px);
  EXPECT_EQ(img.rows, fig.height_px);
  EXPECT_GT(count_non_white(img), static_cast<int>(img.total() / 50)) << path;
  // nothing clipped at the image border: the outermost pixel ring stays white
  const int W = img.cols;
  const int H = img.rows;
  auto white = [](Color c) { return c.r >= 250 && c.g >= 250 && c.b >= 250; };
  EXPECT_EQ(test::count_pixels(img, cv::Rect(0, 0, W, 1), white), W) << path << " top";
  EXPECT_EQ(test::count_pixels(img, cv::Rect(0, H - 1, W, 1), white), W) << path << " bottom";
  EXPECT_EQ(test::count_pixels(img, cv::Rect(0, 0, 1, H), white), H) << path << " left";
  EXPECT_EQ(test::count_pixels(img, cv::Rect(W - 1, 0, 1, H), white), H) << path << " right";
  std::printf("[ artifact ] %s\n", path.c_str());
}

TEST(PlotExamples, BodePlot) {
  check_and_write(bode_figure(1000, 600), "example_bode.png");
  check_and_write(bode_figure(400, 300), "example_bode_thumbnail.png");
  check_and_write(bode_figure(2000, 1200), "example_bode_large.png");
}

TEST(PlotExamples, TrackingErrorWithBand) { check_and_write(tracking_figure(), "example_tracking_error.png"); }

TEST(PlotExamples, ConvergenceOnLogAxis) { check_and_write(convergence_figure(), "example_convergence.png"); }

TEST(PlotExamples, HeatMapWithColourBarAndSegments) { check_and_write(heat_map_figure(), "example_heat_map.png"); }

TEST(PlotExamples, AxisFactorsFindRoomEvenWithoutLabels) {
  // x in 0…3·10⁶ without an x label: the ×10⁶ factor needs its own row; y in metres gets "(×10⁻⁶ m)".
  Series s;
  s.label = "drift";
  s.x = linspace(0.0, 3e6, 50);
  s.y = s.x.array() * 1e-12;
  Figure fig;
  fig.width_px = 640;
  fig.height_px = 400;
  Panel p;
  p.y_label = "position (m)";
  p.series.push_back(s);
  fig.panels = {p};
  check_and_write(fig, "axis_factors.png");
}

TEST(PlotExamples, RenderTimeOfAHundredThousandPointSeries) {
  const Eigen::Index n = 100000;
  Series s;
  s.label = "e";
  s.x = linspace(0.0, 20.0, n);
  s.y = Eigen::VectorXd(n);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (Eigen::Index k = 0; k < n; ++k) s.y[k] = std::sin(2.0 * kPi * 0.3 * s.x[k]) * std::exp(-0.1 * s.x[k]) + noise(rng);
  s.y[31415] = 1.8;  // a spike that must survive decimation
  s.color = method_color("feedback");
  s.line_width = 1.0;
  Figure fig;
  fig.title = "100 000 samples";
  Panel p;
  p.x_label = "time (s)";
  p.y_label = "error (µm)";
  p.series.push_back(s);
  fig.panels = {p};
  render_png(fig);  // warm-up: fonts of this thread, colour tables
  std::vector<double> ms;
  std::vector<double> raster_ms;
  for (int i = 0; i < 15; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat img = render(fig);
    const auto t1 = std::chrono::steady_clock::now();
    const std::vector<unsigned char> png = render_png(fig);
    const auto t2 = std::chrono::steady_clock::now();
    raster_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::sort(ms.begin(), ms.end());
  std::sort(raster_ms.begin(), raster_ms.end());
  std::printf("[ perf ] 1000x600 PNG of a 100000-point series: render_png median %.1f ms (min %.1f), render() alone %.1f ms\n",
              ms[ms.size() / 2], ms.front(), raster_ms[raster_ms.size() / 2]);
  check_and_write(fig, "perf_100k_points.png");
}

}  // namespace
}  // namespace fftune::plot
