#pragma once
// Text rendering for the plotting module: DejaVu Sans through OpenCV's FreeType2 (so µ, °, Ω, ², ³, −,
// ×, superscript exponents render), one renderer per thread because FreeType2 objects are not
// thread-safe. Falls back to OpenCV's Hershey font, with the text transliterated to ASCII, only when
// the DejaVu font files are missing (package fonts-dejavu-core).

#include <opencv2/core.hpp>
#include <opencv2/freetype.hpp>

#include <string>
#include <string_view>
#include <utility>

#include "web/plot/plot.h"

namespace fftune::plot::internal {

enum class Weight { regular, bold };
enum class HAlign { left, center, right };
// top: y is the top of the text box; middle: y is the middle of the digits/capitals; baseline;
// bottom: y is the bottom of the descenders.
enum class VAlign { top, middle, baseline, bottom };

class TextRenderer {
 public:
  // The renderer of the calling thread (created on first use; fonts loaded once per thread).
  static TextRenderer& for_this_thread();

  // Height of the text box above the baseline (capitals and digits) and below it (descenders).
  static int ascent(int size_px) { return (size_px * 76 + 50) / 100; }
  static int descent(int size_px) { return (size_px * 24 + 50) / 100; }
  static int height(int size_px) { return ascent(size_px) + descent(size_px); }

  int width(std::string_view text, int size_px, Weight weight = Weight::regular);
  // Bounding box of the text box that draw() would fill for the same arguments.
  cv::Rect box(std::string_view text, cv::Point anchor, HAlign h, VAlign v, int size_px, Weight weight = Weight::regular);

  void draw(cv::Mat& img, std::string_view text, cv::Point anchor, HAlign h, VAlign v, int size_px, Color color,
            Weight weight = Weight::regular);
  // Rotated 90° counter-clockwise (reads bottom to top), centred on `center`.
  void draw_vertical(cv::Mat& img, std::string_view text, cv::Point center, int size_px, Color color,
                     Weight weight = Weight::regular);

  // The text and size to draw so that it is at most max_width px wide: the size shrinks down to
  // min_size_px, then the end is elided with "…". Returns {"", size} if not even "…" fits.
  std::pair<std::string, int> fit(std::string_view text, int max_width, int size_px, int min_size_px,
                                  Weight weight = Weight::regular);

  bool uses_freetype() const { return !regular_.empty(); }

 private:
  TextRenderer();
  cv::Ptr<cv::freetype::FreeType2>& face(Weight weight) { return weight == Weight::bold && !bold_.empty() ? bold_ : regular_; }
  void draw_baseline(cv::Mat& img, const std::string& text, cv::Point origin, int size_px, Color color, Weight weight);

  cv::Ptr<cv::freetype::FreeType2> regular_;
  cv::Ptr<cv::freetype::FreeType2> bold_;
};

// ASCII transliteration for the Hershey fallback: "−" → "-", "µ" → "u", "°" → "deg", "10⁻⁹" → "10^-9".
std::string to_ascii(std::string_view utf8);

}  // namespace fftune::plot::internal
