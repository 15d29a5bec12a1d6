#pragma once
// Helpers shared by the plotting tests: PNG decoding, artifact output, colour-pixel counting.

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "web/plot/plot.h"

namespace fftune::plot::test {

// FFTUNE_TEST_OUTPUT_DIR/plot, created on first use.
inline std::filesystem::path output_dir() {
  const std::filesystem::path dir = std::filesystem::path(FFTUNE_TEST_OUTPUT_DIR) / "plot";
  std::filesystem::create_directories(dir);
  return dir;
}

// Writes the PNG bytes under output_dir() and returns the path.
inline std::filesystem::path write_artifact(const std::string& name, const std::vector<unsigned char>& png) {
  const std::filesystem::path path = output_dir() / name;
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  return path;
}

inline cv::Mat decode(const std::vector<unsigned char>& png) {
  cv::Mat img = cv::imdecode(png, cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << "PNG did not decode";
  return img;
}

inline Color pixel(const cv::Mat& img, int x, int y) {
  const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
  return Color{p[2], p[1], p[0]};
}

inline bool near(Color a, Color b, int tolerance) {
  return std::abs(a.r - b.r) <= tolerance && std::abs(a.g - b.g) <= tolerance && std::abs(a.b - b.b) <= tolerance;
}

// Pixels in `region` (clipped to the image) for which pred(colour) holds.
template <typename Pred>
int count_pixels(const cv::Mat& img, cv::Rect region, Pred pred) {
  region &= cv::Rect(0, 0, img.cols, img.rows);
  int n = 0;
  for (int y = region.y; y < region.y + region.height; ++y)
    for (int x = region.x; x < region.x + region.width; ++x) n += pred(pixel(img, x, y)) ? 1 : 0;
  return n;
}

inline int count_non_white(const cv::Mat& img) {
  return count_pixels(img, cv::Rect(0, 0, img.cols, img.rows),
                      [](Color c) { return c.r < 250 || c.g < 250 || c.b < 250; });
}

inline Eigen::VectorXd linspace(double a, double b, Eigen::Index n) { return Eigen::VectorXd::LinSpaced(n, a, b); }

// Log-spaced values from 10^a to 10^b.
inline Eigen::VectorXd logspace(double a, double b, Eigen::Index n) {
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, a, b);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = std::pow(10.0, v[i]);
  return v;
}

}  // namespace fftune::plot::test
