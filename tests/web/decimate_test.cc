#include "web/plot/decimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

namespace fftune::plot {
namespace {

// Oracle: per pixel column, the vertical extent of the points (slow and obvious).
std::map<int, std::pair<double, double>> column_extents(const std::vector<cv::Point2d>& pts) {
  std::map<int, std::pair<double, double>> ext;
  for (const cv::Point2d& p : pts) {
    const int c = static_cast<int>(std::floor(p.x));
    auto [it, inserted] = ext.try_emplace(c, p.y, p.y);
    if (!inserted) {
      it->second.first = std::min(it->second.first, p.y);
      it->second.second = std::max(it->second.second, p.y);
    }
  }
  return ext;
}

TEST(DecimateMinMax, KeepsASingleSampleSpike) {
  std::vector<cv::Point2d> pts;
  for (int k = 0; k < 100000; ++k) pts.push_back({k * 1000.0 / 100000.0, k == 61234 ? 10.0 : 300.0});
  const std::vector<cv::Point2d> kept = decimate_min_max(pts);
  EXPECT_LE(kept.size(), 4000u);
  EXPECT_TRUE(std::any_of(kept.begin(), kept.end(), [](const cv::Point2d& p) { return p.y == 10.0; }));
}

TEST(DecimateMinMax, PreservesEveryColumnsExtentAndTheOrder) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 40.0);
  std::vector<cv::Point2d> pts;
  for (int k = 0; k < 50000; ++k) pts.push_back({k * 800.0 / 50000.0, 300.0 + noise(rng)});
  const std::vector<cv::Point2d> kept = decimate_min_max(pts);
  EXPECT_EQ(column_extents(kept), column_extents(pts));
  EXPECT_LE(kept.size(), 4u * 800u);
  for (std::size_t i = 1; i < kept.size(); ++i) EXPECT_LE(kept[i - 1].x, kept[i].x);
  EXPECT_EQ(kept.front(), pts.front());
  EXPECT_EQ(kept.back(), pts.back());
}

TEST(DecimateMinMax, LeavesSparsePointsAlone) {
  const std::vector<cv::Point2d> pts{{0.5, 1.0}, {3.2, 2.0}, {7.9, -1.0}, {12.0, 4.0}};
  EXPECT_EQ(decimate_min_max(pts), pts);
}

TEST(DecimateMinMax, HandlesNonMonotoneX) {
  // An XY trajectory going back and forth: nothing may be lost between runs.
  std::vector<cv::Point2d> pts;
  for (int k = 0; k < 2000; ++k) pts.push_back({100.0 + 50.0 * std::sin(k * 0.01), 100.0 + 50.0 * std::cos(k * 0.013)});
  const std::vector<cv::Point2d> kept = decimate_min_max(pts);
  EXPECT_LT(kept.size(), pts.size());
  EXPECT_EQ(column_extents(kept), column_extents(pts));
}

TEST(DecimateMinMax, EmptyInputGivesEmptyOutput) { EXPECT_TRUE(decimate_min_max({}).empty()); }

}  // namespace
}  // namespace fftune::plot
