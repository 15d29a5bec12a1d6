// The text renderer is internal to the plotting module; these tests pin what layout relies on.
#include "web/plot/text_internal.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <thread>

namespace fftune::plot::internal {
namespace {

cv::Rect ink_box(const cv::Mat& img) {
  cv::Mat gray;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  return cv::boundingRect(gray < 200);
}

TEST(TextRenderer, UsesDejaVuSansWhenInstalled) {
  // fonts-dejavu-core is a declared dependency; the Hershey fallback is for broken installs only.
  EXPECT_TRUE(TextRenderer::for_this_thread().uses_freetype());
}

TEST(TextRenderer, WidthGrowsWithSizeAndLength) {
  TextRenderer& t = TextRenderer::for_this_thread();
  EXPECT_GT(t.width("frequency (Hz)", 26), t.width("frequency (Hz)", 13) * 3 / 2);
  EXPECT_GT(t.width("10⁻⁹ µm", 13), t.width("10", 13));
  EXPECT_EQ(t.width("", 13), 0);
}

TEST(TextRenderer, MiddleAlignmentCentresDigitsOnTheAnchor) {
  TextRenderer& t = TextRenderer::for_this_thread();
  cv::Mat img(100, 200, CV_8UC3, cv::Scalar::all(255));
  t.draw(img, "0123", {100, 50}, HAlign::center, VAlign::middle, 20, Color{0, 0, 0});
  const cv::Rect ink = ink_box(img);
  EXPECT_NEAR(ink.y + ink.height / 2.0, 50.0, 1.5);
  EXPECT_NEAR(ink.x + ink.width / 2.0, 100.0, 2.0);
}

TEST(TextRenderer, RightAlignmentEndsAtTheAnchor) {
  TextRenderer& t = TextRenderer::for_this_thread();
  cv::Mat img(60, 300, CV_8UC3, cv::Scalar::all(255));
  t.draw(img, "−0.25", {250, 30}, HAlign::right, VAlign::middle, 14, Color{0, 0, 0});
  const cv::Rect ink = ink_box(img);
  EXPECT_NEAR(ink.x + ink.width, 250.0, 2.0);
}

TEST(TextRenderer, VerticalTextReadsBottomToTop) {
  TextRenderer& t = TextRenderer::for_this_thread();
  cv::Mat img(300, 100, CV_8UC3, cv::Scalar::all(255));
  t.draw_vertical(img, "magnitude (dB)", {50, 150}, 14, Color{0, 0, 0});
  const cv::Rect ink = ink_box(img);
  EXPECT_GT(ink.height, 3 * ink.width);
  EXPECT_NEAR(ink.y + ink.height / 2.0, 150.0, 3.0);
}

TEST(TextRenderer, TextPartlyOutsideTheImageIsClipped) {
  TextRenderer& t = TextRenderer::for_this_thread();
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar::all(255));
  t.draw(img, "a long label that does not fit", {-30, -5}, HAlign::left, VAlign::top, 16, Color{0, 0, 0});
  t.draw_vertical(img, "a long vertical label", {0, 20}, 16, Color{0, 0, 0});
  SUCCEED();  // no out-of-bounds write (run under ASan with FFTUNE_SANITIZE=ON)
}

TEST(TextRenderer, EachThreadHasItsOwnRenderer) {
  TextRenderer* mine = &TextRenderer::for_this_thread();
  TextRenderer* other = nullptr;
  std::thread([&] { other = &TextRenderer::for_this_thread(); }).join();
  EXPECT_NE(mine, other);
}

TEST(ToAscii, TransliteratesWhatHersheyCannotDraw) {
  EXPECT_EQ(to_ascii("10⁻⁹"), "10^-9");
  EXPECT_EQ(to_ascii("error (µm)"), "error (um)");
  EXPECT_EQ(to_ascii("phase (°)"), "phase (deg)");
  EXPECT_EQ(to_ascii("−180°"), "-180deg");
  EXPECT_EQ(to_ascii("×10³ Ω"), "x10^3 Ohm");
  EXPECT_EQ(to_ascii("MA ± MSD"), "MA +/- MSD");
  EXPECT_EQ(to_ascii("plain"), "plain");
  EXPECT_EQ(to_ascii("\xFF"), "?");
}

}  // namespace
}  // namespace fftune::plot::internal
