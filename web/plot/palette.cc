// Colours: the default cycle, the fixed colour per method name, and the colour-map tables.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "web/plot/plot.h"

namespace fftune::plot {
namespace {

// Tableau 10 (matplotlib "tab10"): designed to stay distinguishable for common colour-vision
// deficiencies when combined with line style, and saturated enough for 2-px lines on white.
constexpr std::array<Color, 10> kTab10{rgb(0x1F77B4), rgb(0xFF7F0E), rgb(0x2CA02C), rgb(0xD62728), rgb(0x9467BD),
                                       rgb(0x8C564B), rgb(0xE377C2), rgb(0x7F7F7F), rgb(0xBCBD22), rgb(0x17BECF)};
constexpr Color kBlue = kTab10[0], kOrange = kTab10[1], kGreen = kTab10[2], kRed = kTab10[3], kPurple = kTab10[4],
                kBrown = kTab10[5], kPink = kTab10[6], kGrey = kTab10[7], kOlive = kTab10[8], kCyan = kTab10[9];
constexpr Color kBlack = rgb(0x000000);

// One table for the whole project. Groups that share a figure are pairwise distinct:
//  compare:   basis, basis_ls, ilc, zpetc, zmetc, nmpzitc, noilc, iv, mdi, mdi_ls (+ feedback, reference)
//  pipeline:  no_feedforward, basis, basis+ilc, basis+training_ilc, basis+deltaf, basis+deltaf_d0
//  loop:      plant, controller, loop, sensitivity, complementary (+ reference)
//  ltv:       feedback, lti, ltv
// ILC results are green throughout (ilc, basis+ilc), the uncompensated loop grey, references black.
constexpr std::array<std::pair<std::string_view, Color>, 29> kMethods{{
    {"reference", kBlack},
    {"feedback", kGrey},
    {"no_feedforward", kGrey},
    {"basis", kBlue},
    {"acc", kBlue},
    {"jerk", kBlue},
    {"snap", kBlue},
    {"basis+ilc", kGreen},
    {"basis+deltaf", kRed},
    {"basis+training_ilc", kOlive},  // seed 000 Fig. 9b e2
    {"basis+deltaf_d0", kOrange},     // seed 000 Fig. 9a e3
    {"deltaf", kRed},
    {"ilc", kGreen},
    {"zpetc", kOrange},
    {"zmetc", kOlive},
    {"nmpzitc", kPurple},
    {"noilc", kBrown},
    {"iv", kPink},
    {"iv_basis", kPink},
    {"mdi", kCyan},
    // The least-squares variants of the compare job: darker shades of their IV methods.
    {"basis_ls", rgb(0x0B3D73)},
    {"mdi_ls", rgb(0x0A6E68)},
    {"lti", kBlue},
    {"ltv", kRed},
    {"plant", kBlue},
    {"controller", kOrange},
    {"loop", kPurple},
    {"sensitivity", kRed},
    {"complementary", kGreen},
}};

std::string normalized(std::string_view name) {
  std::string s;
  for (char c : name)
    if (!std::isspace(static_cast<unsigned char>(c))) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// FNV-1a, 64 bit: stable across processes, builds and standard libraries (unlike std::hash).
std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 14695981039346656037ull;
  for (char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

int opencv_map(ColorMap map) {
  switch (map) {
    case ColorMap::viridis: return cv::COLORMAP_VIRIDIS;
    case ColorMap::magma: return cv::COLORMAP_MAGMA;
    case ColorMap::inferno: return cv::COLORMAP_INFERNO;
    case ColorMap::cividis: return cv::COLORMAP_CIVIDIS;
  }
  return cv::COLORMAP_VIRIDIS;
}

using Table = std::array<Color, 256>;

// OpenCV ships matplotlib's 256-entry tables; we read them once through applyColorMap rather than
// copying 4 × 768 numbers into this file.
Table build_table(ColorMap map) {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::Mat bgr;
  cv::applyColorMap(ramp, bgr, opencv_map(map));
  Table t{};
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b p = bgr.at<cv::Vec3b>(0, i);
    t[static_cast<std::size_t>(i)] = Color{p[2], p[1], p[0]};
  }
  return t;
}

const Table& table(ColorMap map) {
  // Function-local statics: initialised once, thread-safely (C++11 magic statics).
  static const Table viridis = build_table(ColorMap::viridis);
  static const Table magma = build_table(ColorMap::magma);
  static const Table inferno = build_table(ColorMap::inferno);
  static const Table cividis = build_table(ColorMap::cividis);
  switch (map) {
    case ColorMap::viridis: return viridis;
    case ColorMap::magma: return magma;
    case ColorMap::inferno: return inferno;
    case ColorMap::cividis: return cividis;
  }
  return viridis;
}

}  // namespace

Color palette_color(std::size_t index) { return kTab10[index % kTab10.size()]; }

Color method_color(std::string_view method) {
  const std::string key = normalized(method);
  for (const auto& [name, color] : kMethods)
    if (name == key) return color;
  return palette_color(static_cast<std::size_t>(fnv1a(key) % kTab10.size()));
}

Color colormap_color(ColorMap map, double t) {
  if (!(t >= 0.0)) t = 0.0;  // also NaN
  const long i = std::lround(std::min(t, 1.0) * 255.0);
  return table(map)[static_cast<std::size_t>(i)];
}

}  // namespace fftune::plot
