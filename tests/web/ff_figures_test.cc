// What the feedforward figures put on their panels (the data, not the pixels): checked against
// the inputs computed by hand.
#include "web/figures/ff_figures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/presets/presets.h"
#include "web/plot/plot.h"

namespace fftune::figures {
namespace {

const plot::Series* find_series(const plot::Panel& p, const std::string& label) {
  for (const auto& s : p.series)
    if (s.label == label) return &s;
  return nullptr;
}

// Evaluations 1…5 in nm: mdi 30, zpetc 20, mdi 25, (diverged ∞), zpetc 10. The best so far is
// 30, 20, 20, 20, 10 — as steps, (k, best_{k-1}) → (k, best_k); the diverged run is in neither.
TEST(EvaluationTimeline, BestSoFarStepsAndOneDotPerEvaluation) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<EvaluationPoint> points{{"mdi", 30e-9}, {"zpetc", 20e-9}, {"mdi", 25e-9}, {"mdi", inf}, {"zpetc", 10e-9}};
  const plot::Figure f = evaluation_timeline_figure(points, "m", "t", {1000, 450});
  ASSERT_EQ(f.panels.size(), 1u);
  const plot::Panel& p = f.panels[0];
  EXPECT_EQ(p.y_label, "RMS error (nm)");
  EXPECT_EQ(p.y_scale, plot::Scale::log10);
  EXPECT_EQ(p.x_ticks, plot::TickRule::integer);
  const plot::Series* best = find_series(p, "best so far");
  ASSERT_NE(best, nullptr);
  const std::vector<double> before{NAN, 30, 20, 20, 20}, after{30, 20, 20, 20, 10};
  ASSERT_EQ(best->y.size(), 10);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(best->x(2 * k), k + 1);
    EXPECT_EQ(best->x(2 * k + 1), k + 1);
    if (std::isnan(before[static_cast<std::size_t>(k)])) EXPECT_TRUE(std::isnan(best->y(2 * k)));
    else EXPECT_NEAR(best->y(2 * k), before[static_cast<std::size_t>(k)], 1e-9);
    EXPECT_NEAR(best->y(2 * k + 1), after[static_cast<std::size_t>(k)], 1e-9);
  }
  // Dots: mdi at 1 and 3 (not the diverged 4th), zpetc at 2 and 5, each followed by a gap.
  auto dots = [&](const std::string& m) {
    std::vector<double> xs;
    const plot::Series* s = find_series(p, m);
    EXPECT_NE(s, nullptr) << m;
    if (!s) return xs;
    EXPECT_TRUE(s->markers);
    EXPECT_EQ(s->color, plot::method_color(m));
    for (Eigen::Index i = 0; i < s->y.size(); ++i) {
      if (std::isfinite(s->y(i))) {
        xs.push_back(s->x(i));
        EXPECT_TRUE(i + 1 < s->y.size() && std::isnan(s->y(i + 1))) << "a gap after every dot";
      }
    }
    return xs;
  };
  EXPECT_EQ(dots("mdi"), (std::vector<double>{1, 3}));
  EXPECT_EQ(dots("zpetc"), (std::vector<double>{2, 5}));
}

}  // namespace
}  // namespace fftune::figures

namespace fftune::plot {
namespace {

// The data link of a figure: every finite sample of every series, band edges, markers and heat
// map cells, in the units the axes show — here written out by hand.
// 1/P of a mass (P has two poles at z = 1) starts at +180°, the phase of m s², and a curve that
// equals 1/P lies on it, not 360° away.
TEST(FeedforwardBode, ThePlantInverseOfAMassStartsAtPlus180Degrees) {
  const AxisModel dai = dai_double_mass();
  Eigen::VectorXd f(200);
  for (Eigen::Index i = 0; i < f.size(); ++i) f(i) = 0.1 * std::pow(2400.0 / 0.1, static_cast<double>(i) / 199.0);
  const Eigen::VectorXcd inverse = dai.plant.frequency_response_siso(f).cwiseInverse();
  const plot::Figure fig = figures::feedforward_bode_figure(dai.plant, f, {{"same as 1/P", "basis", inverse}}, "N", "m", "t", {1000, 800});
  ASSERT_EQ(fig.panels.size(), 2u);
  const plot::Panel& phase = fig.panels[1];
  ASSERT_EQ(phase.series.size(), 2u);
  for (const auto& s : phase.series) {
    EXPECT_NEAR(s.y(0), 180.0, 1.0);
    // Every point is arg(1/P) on that branch.
    for (Eigen::Index i = 0; i < f.size(); ++i) {
      const double wrapped = std::remainder(s.y(i) - std::arg(inverse(i)) * 180.0 / M_PI, 360.0);
      EXPECT_NEAR(wrapped, 0.0, 1e-9) << i;
    }
  }
}

TEST(FigureCsv, LongFormOfEverythingPlotted) {
  Figure f;
  f.share_x = true;
  Panel top;
  top.y_label = "error (nm)";
  top.series.push_back({"a, quoted", Eigen::Vector3d(0, 1, 2), Eigen::Vector3d(5, NAN, 7), std::nullopt});
  top.bands.push_back({"MA", Eigen::Vector2d(0, 1), Eigen::Vector2d(-1, -2), Eigen::Vector2d(1, 2), std::nullopt});
  top.markers.push_back({Orientation::vertical, 0.5, "change"});
  Panel bottom;
  bottom.x_label = "time (s)";
  bottom.y_label = "f (Hz)";
  HeatMap h;
  h.values = (Eigen::Matrix2d() << 1, 2, 3, NAN).finished();
  h.x_range = {0, 2};
  h.y_range = {0, 20};
  h.color_label = "|W|";
  bottom.heat_map = h;
  f.panels = {top, bottom};
  EXPECT_EQ(figure_csv(f),
            "panel,x_label,y_label,series,x,y,value\n"
            "0,time (s),error (nm),\"a, quoted\",0,5,\n"
            "0,time (s),error (nm),\"a, quoted\",2,7,\n"
            "0,time (s),error (nm),MA (lower),0,-1,\n"
            "0,time (s),error (nm),MA (lower),1,-2,\n"
            "0,time (s),error (nm),MA (upper),0,1,\n"
            "0,time (s),error (nm),MA (upper),1,2,\n"
            "0,time (s),error (nm),marker: change,0.5,,\n"
            "1,time (s),f (Hz),heat map: |W|,0.5,5,1\n"
            "1,time (s),f (Hz),heat map: |W|,1.5,5,2\n"
            "1,time (s),f (Hz),heat map: |W|,0.5,15,3\n");
}

// A map above 100 000 cells is averaged over f × f blocks: 400 × 400 (160 000) → f = 2, 200 × 200.
TEST(FigureCsv, LargeHeatMapsAreBlockMeans) {
  Figure f;
  Panel p;
  HeatMap h;
  h.values = Eigen::MatrixXd::NullaryExpr(400, 400, [](Eigen::Index i, Eigen::Index j) { return static_cast<double>(i + j); });
  h.x_range = {0, 400};
  h.y_range = {0, 400};
  p.heat_map = h;
  f.panels = {p};
  const std::string csv = figure_csv(f);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 200 * 200);
  // Block (0, 0) holds 0, 1, 1, 2: mean 1, centred at (1, 1).
  EXPECT_NE(csv.find("0,,,heat map (2×2 block means),1,1,1\n"), std::string::npos);
}

}  // namespace
}  // namespace fftune::plot
