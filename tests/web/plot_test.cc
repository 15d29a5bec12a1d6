#include "web/plot/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>

#include "core/common/error.h"
#include "tests/web/plot_test_support.h"

namespace fftune::plot {
namespace {

using test::count_non_white;
using test::count_pixels;
using test::decode;
using test::linspace;
using test::pixel;
using test::write_artifact;

constexpr Color kMagenta = rgb(0xFF00FF);
constexpr Color kPureRed = rgb(0xFF0000);
constexpr Color kPureBlue = rgb(0x0000FF);

// Strong magenta only (antialiased fringes blend towards white or grey and do not count).
bool magenta(Color c) { return c.r > 150 && c.b > 150 && c.g < 100; }
bool red(Color c) { return c.r > 200 && c.g < 80 && c.b < 80; }
bool blue(Color c) { return c.b > 200 && c.r < 80 && c.g < 80; }

Figure one_series_figure(Series s, int w = 1000, int h = 600) {
  Figure f;
  f.width_px = w;
  f.height_px = h;
  Panel p;
  p.x_label = "time (s)";
  p.y_label = "position (mm)";
  p.series.push_back(std::move(s));
  f.panels.push_back(std::move(p));
  return f;
}

Series sine(int n = 500) {
  Series s;
  s.label = "sine";
  s.x = linspace(0.0, 1.0, n);
  s.y = (2.0 * std::numbers::pi * 3.0 * s.x.array()).sin();
  return s;
}

// Column of the first pixel satisfying pred on the given row inside [x0, x1).
int first_column(const cv::Mat& img, int row, int x0, int x1, bool (*pred)(Color)) {
  for (int x = x0; x < x1; ++x)
    if (pred(pixel(img, x, row))) return x;
  return -1;
}

TEST(RenderPng, HasTheRequestedSize) {
  for (auto [w, h] : {std::pair{1000, 600}, {320, 240}, {1920, 1080}, {200, 4000}}) {
    const cv::Mat img = decode(render_png(one_series_figure(sine(), w, h)));
    EXPECT_EQ(img.cols, w);
    EXPECT_EQ(img.rows, h);
  }
}

TEST(RenderPng, IsNotBlank) {
  const std::vector<unsigned char> png = render_png(one_series_figure(sine()));
  write_artifact("basic_sine.png", png);
  const cv::Mat img = decode(png);
  EXPECT_GT(count_non_white(img), 5000);
  EXPECT_EQ(pixel(img, 2, 2), (Color{255, 255, 255}));  // white background
}

TEST(RenderPng, SeriesIsClippedToThePlotArea) {
  Series s = sine(2000);
  s.label.clear();  // no legend: its line sample would be magenta too
  s.y *= 5.0;       // far beyond the fixed limits
  s.color = kMagenta;
  s.line_width = 3.0;
  Figure f = one_series_figure(s);
  f.panels[0].y_limits = Limits{-1.0, 1.0};
  f.panels[0].x_limits = Limits{0.1, 0.9};
  FigureLayout layout;
  const cv::Mat img = render(f, &layout);
  write_artifact("clipping.png", [&] { std::vector<unsigned char> b; cv::imencode(".png", img, b); return b; }());
  const cv::Rect plot = layout.panels.at(0).plot_area;
  const cv::Rect inside(plot.x, plot.y, plot.width + 1, plot.height + 1);
  const int total = count_pixels(img, cv::Rect(0, 0, img.cols, img.rows), magenta);
  const int in = count_pixels(img, inside, magenta);
  EXPECT_GT(in, 1000);
  EXPECT_EQ(total, in) << "series pixels outside the plot area";
  // the frame stays black where the clipped line crosses it
  for (int y = plot.y; y <= plot.y + plot.height; ++y) EXPECT_FALSE(magenta(pixel(img, plot.x, y))) << y;
}

TEST(RenderPng, LogAxisPutsDecadesWhereLog10MappingSays) {
  Figure f = one_series_figure(Series{});
  Panel& p = f.panels[0];
  p.series.clear();
  p.x_scale = Scale::log10;
  p.x_limits = Limits{1.0, 1e4};
  p.y_limits = Limits{0.0, 1.0};
  p.grid = false;
  for (auto [value, color] : {std::pair{100.0, kPureRed}, {10.0, kPureBlue}}) {
    Marker m;
    m.value = value;
    m.color = color;
    m.style = LineStyle::solid;
    p.markers.push_back(m);
  }
  FigureLayout layout;
  const cv::Mat img = render(f, &layout);
  const cv::Rect plot = layout.panels.at(0).plot_area;
  const int row = plot.y + plot.height / 2;
  EXPECT_NEAR(first_column(img, row, plot.x, plot.x + plot.width, red), plot.x + 0.5 * plot.width, 1.0);
  EXPECT_NEAR(first_column(img, row, plot.x, plot.x + plot.width, blue), plot.x + 0.25 * plot.width, 1.0);

  // the grid: a major line at the decade 10³ (3/4 of the width), a lighter minor one at 2 (log10 2 / 4)
  p.markers.clear();
  p.grid = true;
  const cv::Mat grid = render(f, &layout);
  const cv::Rect area = layout.panels.at(0).plot_area;
  const int mid = area.y + area.height / 2;
  const Color major = pixel(grid, static_cast<int>(std::lround(area.x + 0.75 * area.width)), mid);
  const Color minor = pixel(grid, static_cast<int>(std::lround(area.x + std::log10(2.0) / 4.0 * area.width)), mid);
  const Color between = pixel(grid, static_cast<int>(std::lround(area.x + std::log10(1.5) / 4.0 * area.width)), mid);
  EXPECT_LT(major.r, minor.r);
  EXPECT_LT(minor.r, 250);
  EXPECT_EQ(between, (Color{255, 255, 255}));
}

TEST(RenderPng, DecimationKeepsASingleSampleSpike) {
  Series s;
  s.x = linspace(0.0, 10.0, 100000);
  s.y = Eigen::VectorXd::Zero(100000);
  s.y[54321] = 1.0;
  s.color = kPureBlue;
  s.line_width = 1.0;
  Figure f = one_series_figure(s);
  f.panels[0].y_limits = Limits{-0.2, 1.2};
  FigureLayout layout;
  const cv::Mat img = render(f, &layout);
  const cv::Rect plot = layout.panels.at(0).plot_area;
  const double spike_x = plot.x + 5.4321 / 10.0 * plot.width;
  const double spike_y = plot.y + (1.2 - 1.0) / 1.4 * plot.height;
  int top = -1;
  for (int y = plot.y + 1; y < plot.y + plot.height && top < 0; ++y)
    for (int x = plot.x + 1; x < plot.x + plot.width; ++x)
      if (blue(pixel(img, x, y))) {
        top = y;
        EXPECT_NEAR(x, spike_x, 2.0);
        break;
      }
  EXPECT_NEAR(top, spike_y, 2.0);
}

TEST(RenderPng, NonFiniteSamplesLeaveAGap) {
  Series s;
  s.x = linspace(0.0, 1.0, 1001);
  s.y = Eigen::VectorXd::Constant(1001, 0.5);
  for (int k = 400; k <= 600; ++k) s.y[k] = k % 2 == 0 ? std::nan("") : std::numeric_limits<double>::infinity();
  s.color = kPureBlue;
  Figure f = one_series_figure(s);
  f.panels[0].x_limits = Limits{0.0, 1.0};
  f.panels[0].y_limits = Limits{0.0, 1.0};
  f.panels[0].legend = LegendPlacement::hidden;
  FigureLayout layout;
  const cv::Mat img = render(f, &layout);
  const cv::Rect plot = layout.panels.at(0).plot_area;
  const int row_band_top = plot.y + plot.height / 2 - 3;
  auto blue_in_columns = [&](double t0, double t1) {
    const int x0 = plot.x + static_cast<int>(t0 * plot.width);
    const int x1 = plot.x + static_cast<int>(t1 * plot.width);
    return count_pixels(img, cv::Rect(x0, row_band_top, x1 - x0, 7),
                        [](Color c) { return c.b > 200 && c.b - c.r > 60 && c.b - c.g > 60; });  // incl. AA fringe
  };
  EXPECT_EQ(blue_in_columns(0.42, 0.58), 0);
  EXPECT_GT(blue_in_columns(0.1, 0.35), 100);
  EXPECT_GT(blue_in_columns(0.65, 0.9), 100);
}

TEST(RenderPng, InvalidSizesThrowNamingTheField) {
  Figure f = one_series_figure(sine());
  f.width_px = 100;
  try {
    render_png(f);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "width_px");
    EXPECT_NE(std::string(e.what()).find("100"), std::string::npos);
  }
  f.width_px = 1000;
  f.height_px = 5000;
  try {
    render_png(f);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {  // the server catches the std type
    EXPECT_NE(std::string(e.what()).find("height_px"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("5000"), std::string::npos);
  }
}

TEST(RenderPng, InconsistentDataThrowsNamingTheField) {
  Figure f = one_series_figure(sine());
  f.panels[0].series[0].y.conservativeResize(10);
  try {
    render(f);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "panels[0].series[0].y");
  }
  Figure g = one_series_figure(sine());
  g.panels[0].x_scale = Scale::log10;
  g.panels[0].x_limits = Limits{0.0, 10.0};
  try {
    render(g);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "panels[0].x_limits");
  }
  Figure h = one_series_figure(sine());
  h.height_ratios = {1.0, 2.0};
  EXPECT_THROW(render(h), InvalidArgument);
  Figure none;
  EXPECT_THROW(render(none), InvalidArgument);
}

TEST(RenderPng, PanelWithoutDataSaysSo) {
  Figure f = one_series_figure(Series{});
  f.panels[0].series.push_back(sine());
  f.panels[0].series.back().y.setConstant(std::nan(""));  // all NaN: nothing drawable either
  FigureLayout layout;
  const cv::Mat img = render(f, &layout);
  write_artifact("no_data.png", [&] { std::vector<unsigned char> b; cv::imencode(".png", img, b); return b; }());
  const cv::Rect plot = layout.panels.at(0).plot_area;
  const cv::Rect center(plot.x + plot.width / 2 - 40, plot.y + plot.height / 2 - 10, 80, 20);
  const int grey_text = count_pixels(img, center, [](Color c) { return c.r < 170 && c.r == c.g && c.g == c.b; });
  EXPECT_GT(grey_text, 20);
}

TEST(RenderPng, LegendGoesToAnEmptyCorner) {
  Series s;
  s.label = "rising";
  s.x = linspace(0.0, 1.0, 200);
  s.y = s.x;  // corner to corner: only the upper-left and lower-right corners are free
  Figure f = one_series_figure(s);
  f.panels[0].x_limits = Limits{0.0, 1.0};
  f.panels[0].y_limits = Limits{0.0, 1.0};
  FigureLayout layout;
  render(f, &layout);
  const PanelLayout& p = layout.panels.at(0);
  ASSERT_TRUE(p.legend.has_value());
  EXPECT_LT(p.legend->x + p.legend->width / 2, p.plot_area.x + p.plot_area.width / 2);
  EXPECT_LT(p.legend->y + p.legend->height / 2, p.plot_area.y + p.plot_area.height / 2);
}

TEST(RenderPng, LegendMovesBelowWhenEveryCornerIsCrowded) {
  Series s;
  s.label = "noise";
  s.x = linspace(0.0, 1.0, 4000);
  s.y = Eigen::VectorXd::Zero(4000);
  for (Eigen::Index k = 0; k < s.y.size(); ++k) s.y[k] = std::sin(0.37 * static_cast<double>(k * k));
  Figure f = one_series_figure(s);
  f.panels[0].y_limits = Limits{-0.9, 0.9};
  FigureLayout crowded;
  const cv::Mat img = render(f, &crowded);
  write_artifact("legend_below.png", [&] { std::vector<unsigned char> b; cv::imencode(".png", img, b); return b; }());
  EXPECT_FALSE(crowded.panels.at(0).legend.has_value());
  f.panels[0].legend = LegendPlacement::hidden;
  FigureLayout without;
  render(f, &without);
  EXPECT_LT(crowded.panels[0].plot_area.height, without.panels[0].plot_area.height);  // room made below
}

TEST(RenderPng, DashedLinesHaveGaps) {
  Series s;
  s.x = linspace(0.0, 1.0, 2);
  s.y = Eigen::VectorXd::Constant(2, 0.5);
  s.color = kPureBlue;
  s.style = LineStyle::dashed;
  Figure f = one_series_figure(s);
  f.panels[0].y_limits = Limits{0.0, 1.0};
  f.panels[0].grid = false;
  FigureLayout layout;
  const cv::Mat img = render(f, &layout);
  const cv::Rect plot = layout.panels.at(0).plot_area;
  const int row = plot.y + plot.height / 2;
  int on = 0;
  int switches = 0;
  bool previous = false;
  for (int x = plot.x + 2; x < plot.x + plot.width - 2; ++x) {
    bool any = false;
    for (int dy = -1; dy <= 1; ++dy) any = any || blue(pixel(img, x, row + dy));
    on += any ? 1 : 0;
    switches += any != previous ? 1 : 0;
    previous = any;
  }
  EXPECT_GT(switches, 40);
  EXPECT_GT(on, plot.width / 3);
  EXPECT_LT(on, plot.width * 5 / 6);
}

TEST(RenderPng, ConcurrentRendersMatchSerialBytes) {
  std::vector<Figure> figures;
  for (int i = 0; i < 8; ++i) {
    Series s = sine(300 + 100 * i);
    s.label = "series " + std::to_string(i);
    s.y *= 1.0 + i;
    Figure f = one_series_figure(s, 600 + 50 * i, 400 + 20 * i);
    f.title = "figure " + std::to_string(i) + " — µm, °, Ω";
    figures.push_back(std::move(f));
  }
  std::vector<std::vector<unsigned char>> serial;
  for (const Figure& f : figures) serial.push_back(render_png(f));
  std::vector<std::vector<unsigned char>> parallel(figures.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < figures.size(); i += 4) parallel[i] = render_png(figures[i]);
    });
  for (std::thread& th : threads) th.join();
  for (std::size_t i = 0; i < figures.size(); ++i) EXPECT_EQ(parallel[i], serial[i]) << "figure " << i;
}

TEST(RenderPng, HeatMapColourBarEndsAreTheColourMapEnds) {
  Figure f;
  Panel p;
  p.x_label = "time (s)";
  p.y_label = "frequency (Hz)";
  HeatMap h;
  h.values = Eigen::MatrixXd(20, 30);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 30; ++j) h.values(i, j) = i + j;
  h.x_range = Limits{0.0, 0.3};
  h.y_range = Limits{0.0, 2000.0};
  h.color_label = "energy (dB)";
  p.heat_map = h;
  f.panels.push_back(p);
  FigureLayout layout;
  const cv::Mat img = render(f, &layout);
  write_artifact("heat_map_basic.png", [&] { std::vector<unsigned char> b; cv::imencode(".png", img, b); return b; }());
  const PanelLayout& pl = layout.panels.at(0);
  ASSERT_TRUE(pl.color_bar.has_value());
  const cv::Rect bar = *pl.color_bar;
  EXPECT_GT(bar.x, pl.plot_area.x + pl.plot_area.width);
  EXPECT_LT(bar.x + bar.width, img.cols);
  const int cx = bar.x + bar.width / 2;
  EXPECT_EQ(pixel(img, cx, bar.y + 1), colormap_color(ColorMap::viridis, 1.0));
  EXPECT_EQ(pixel(img, cx, bar.y + bar.height - 1), colormap_color(ColorMap::viridis, 0.0));
  // the lowest cell (bottom left) has the lowest colour, the highest (top right) the highest
  EXPECT_EQ(pixel(img, pl.plot_area.x + 3, pl.plot_area.y + pl.plot_area.height - 3), colormap_color(ColorMap::viridis, 0.0));
  EXPECT_EQ(pixel(img, pl.plot_area.x + pl.plot_area.width - 3, pl.plot_area.y + 3), colormap_color(ColorMap::viridis, 1.0));
}

TEST(RenderPng, ExtremeSizesRenderOrThrowTheTypedError) {
  for (auto [w, h] : {std::pair{200, 200}, {200, 4000}, {4000, 200}, {4000, 4000}}) {
    for (int panels : {1, 3, 8}) {
      Figure f;
      f.width_px = w;
      f.height_px = h;
      f.title = "a figure title that is rather long for a thumbnail";
      for (int i = 0; i < panels; ++i) {
        Panel p;
        p.title = "panel " + std::to_string(i);
        p.x_label = "time (s)";
        p.y_label = "error (µm)";
        Series s = sine();
        s.y *= std::pow(10.0, 3 * i - 6);  // labels from ×10⁻⁶ to ×10¹⁵
        p.series.push_back(s);
        if (i == 1) {
          HeatMap hm;
          hm.values = Eigen::MatrixXd::Random(5, 7);
          hm.x_range = Limits{0.0, 1.0};
          hm.y_range = Limits{-1.0, 1.0};
          hm.color_label = "value (1)";
          p.heat_map = hm;
        }
        f.panels.push_back(p);
      }
      try {
        const cv::Mat img = decode(render_png(f));
        EXPECT_EQ(img.cols, w);
        EXPECT_EQ(img.rows, h);
      } catch (const InvalidArgument& e) {
        EXPECT_TRUE(e.field() == "height_px" || e.field() == "width_px") << e.what();
        EXPECT_TRUE(panels > 1 || h < 300) << w << "x" << h << " " << e.what();
      }
    }
  }
}

TEST(RenderPng, AbsurdValuesDoNotBreakTheAxes) {
  Series s;
  s.x = linspace(0.0, 1.0, 5);
  s.y = Eigen::VectorXd(5);
  s.y << 1.0, 1e308, -1e308, 1.0 + 1e-15, 1.0;
  Figure f = one_series_figure(s);
  FigureLayout layout;
  EXPECT_NO_THROW(render(f, &layout));
  EXPECT_TRUE(std::isfinite(layout.panels.at(0).y_limits.max - layout.panels.at(0).y_limits.min));
  Figure g = one_series_figure(sine());
  g.panels[0].y_limits = Limits{1.0, 1.0 + 1e-15};
  EXPECT_THROW(render(g), InvalidArgument);
}

TEST(RenderPng, SharedXPanelsAlign) {
  Figure f;
  f.share_x = true;
  for (int i = 0; i < 3; ++i) {
    Panel p;
    p.y_label = i == 0 ? "magnitude (dB)" : "phase (°)";
    p.x_label = "frequency (Hz)";
    p.x_scale = Scale::log10;
    Series s;
    s.x = test::logspace(0.0, 3.0, 100);
    s.y = s.x.array().log10() * (i == 0 ? -20000.0 : -90.0);  // very different label widths
    p.series.push_back(s);
    f.panels.push_back(p);
  }
  f.height_ratios = {2.0, 1.0, 1.0};
  FigureLayout layout;
  render(f, &layout);
  ASSERT_EQ(layout.panels.size(), 3u);
  for (const PanelLayout& p : layout.panels) {
    EXPECT_EQ(p.plot_area.x, layout.panels[0].plot_area.x);
    EXPECT_EQ(p.plot_area.width, layout.panels[0].plot_area.width);
    EXPECT_EQ(p.x_limits.min, layout.panels[0].x_limits.min);
    EXPECT_EQ(p.x_limits.max, layout.panels[0].x_limits.max);
  }
  EXPECT_NEAR(layout.panels[0].plot_area.height, 2.0 * layout.panels[1].plot_area.height, 2.0);
  for (std::size_t i = 1; i < 3; ++i)
    EXPECT_GT(layout.panels[i].plot_area.y, layout.panels[i - 1].plot_area.y + layout.panels[i - 1].plot_area.height);
}

}  // namespace
}  // namespace fftune::plot
