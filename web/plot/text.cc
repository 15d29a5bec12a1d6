#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include "web/plot/raster_internal.h"
#include "web/plot/text_internal.h"

namespace fftune::plot::internal {
namespace {

constexpr std::array<const char*, 3> kRegularFonts{"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                                   "/usr/share/fonts/TTF/DejaVuSans.ttf",
                                                   "/usr/share/fonts/dejavu/DejaVuSans.ttf"};
constexpr std::array<const char*, 3> kBoldFonts{"/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf",
                                                "/usr/share/fonts/TTF/DejaVuSans-Bold.ttf",
                                                "/usr/share/fonts/dejavu/DejaVuSans-Bold.ttf"};

cv::Ptr<cv::freetype::FreeType2> load_font(const std::array<const char*, 3>& paths) {
  for (const char* path : paths) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) continue;
    try {
      cv::Ptr<cv::freetype::FreeType2> face = cv::freetype::createFreeType2();
      face->loadFontData(path, 0);
      return face;
    } catch (const cv::Exception&) {
      // unreadable font file: try the next one, then fall back to Hershey
    }
  }
  return {};
}

// Hershey fallback, used only when DejaVu Sans is missing: FONT_HERSHEY_SIMPLEX capitals are 22 units
// high at scale 1; we match the DejaVu cap height (0.73 em).
double hershey_scale(int size_px) { return 0.73 * size_px / 22.0; }
int hershey_thickness(int size_px, Weight weight) { return std::max(1, size_px / 16) + (weight == Weight::bold ? 1 : 0); }

// Decodes one UTF-8 code point at s[i], advancing i; invalid bytes decode as U+FFFD.
char32_t next_code_point(std::string_view s, std::size_t& i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  int extra = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
  if (extra < 0 || i + static_cast<std::size_t>(extra) >= s.size()) {
    ++i;
    return 0xFFFD;
  }
  char32_t cp = extra == 0 ? c : c & (0x3F >> extra);
  for (int k = 1; k <= extra; ++k) cp = (cp << 6) | (byte(i + static_cast<std::size_t>(k)) & 0x3F);
  i += static_cast<std::size_t>(extra) + 1;
  return cp;
}

}  // namespace

std::string to_ascii(std::string_view utf8) {
  std::string out;
  bool superscript = false;
  for (std::size_t i = 0; i < utf8.size();) {
    const char32_t cp = next_code_point(utf8, i);
    const char* sup = nullptr;
    switch (cp) {
      case 0x2070: sup = "0"; break;
      case 0x00B9: sup = "1"; break;
      case 0x00B2: sup = "2"; break;
      case 0x00B3: sup = "3"; break;
      case 0x2074: sup = "4"; break;
      case 0x2075: sup = "5"; break;
      case 0x2076: sup = "6"; break;
      case 0x2077: sup = "7"; break;
      case 0x2078: sup = "8"; break;
      case 0x2079: sup = "9"; break;
      case 0x207B: sup = "-"; break;
      default: break;
    }
    if (sup != nullptr) {
      if (!superscript) out += '^';
      out += sup;
      superscript = true;
      continue;
    }
    superscript = false;
    if (cp < 0x80) {
      out += static_cast<char>(cp);
      continue;
    }
    switch (cp) {
      case 0x2212: case 0x2013: case 0x2014: out += '-'; break;
      case 0x00B5: case 0x03BC: out += 'u'; break;
      case 0x00B0: out += "deg"; break;
      case 0x03A9: out += "Ohm"; break;
      case 0x00D7: out += 'x'; break;
      case 0x00B1: out += "+/-"; break;
      case 0x0394: out += "Delta"; break;
      case 0x03B1: out += "alpha"; break;
      case 0x03B2: out += "beta"; break;
      case 0x03B3: out += "gamma"; break;
      case 0x03C9: out += "omega"; break;
      case 0x2264: out += "<="; break;
      case 0x2265: out += ">="; break;
      default: out += '?'; break;
    }
  }
  return out;
}

TextRenderer::TextRenderer() : regular_(load_font(kRegularFonts)), bold_(load_font(kBoldFonts)) {}

TextRenderer& TextRenderer::for_this_thread() {
  thread_local TextRenderer renderer;
  return renderer;
}

int TextRenderer::width(std::string_view text, int size_px, Weight weight) {
  if (text.empty()) return 0;
  int baseline = 0;
  if (uses_freetype()) return face(weight)->getTextSize(std::string(text), size_px, -1, &baseline).width;
  return cv::getTextSize(to_ascii(text), cv::FONT_HERSHEY_SIMPLEX, hershey_scale(size_px),
                         hershey_thickness(size_px, weight), &baseline)
      .width;
}

std::pair<std::string, int> TextRenderer::fit(std::string_view text, int max_width, int size_px, int min_size_px,
                                              Weight weight) {
  std::string s(text);
  int size = size_px;
  while (size > min_size_px && width(s, size, weight) > max_width) --size;
  if (width(s, size, weight) <= max_width) return {s, size};
  // Elide: drop whole UTF-8 code points from the end until "text…" fits.
  while (!s.empty()) {
    std::size_t cut = s.size() - 1;
    while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
    s.erase(cut);
    while (!s.empty() && s.back() == ' ') s.pop_back();
    if (width(s + "\u2026", size, weight) <= max_width) return {s + "\u2026", size};
  }
  return {width("\u2026", size, weight) <= max_width ? "\u2026" : "", size};
}

cv::Rect TextRenderer::box(std::string_view text, cv::Point anchor, HAlign h, VAlign v, int size_px, Weight weight) {
  const int w = width(text, size_px, weight);
  const int x = h == HAlign::left ? anchor.x : h == HAlign::center ? anchor.x - w / 2 : anchor.x - w;
  int baseline = anchor.y;
  switch (v) {
    case VAlign::top: baseline = anchor.y + ascent(size_px); break;
    case VAlign::middle: baseline = anchor.y + (size_px * 365 + 500) / 1000; break;
    case VAlign::baseline: break;
    case VAlign::bottom: baseline = anchor.y - descent(size_px); break;
  }
  return {x, baseline - ascent(size_px), w, height(size_px)};
}

void TextRenderer::draw(cv::Mat& img, std::string_view text, cv::Point anchor, HAlign h, VAlign v, int size_px,
                        Color color, Weight weight) {
  if (text.empty()) return;
  const cv::Rect b = box(text, anchor, h, v, size_px, weight);
  draw_baseline(img, std::string(text), {b.x, b.y + ascent(size_px)}, size_px, color, weight);
}

void TextRenderer::draw_baseline(cv::Mat& img, const std::string& text, cv::Point origin, int size_px, Color color,
                                 Weight weight) {
  if (uses_freetype()) {
    face(weight)->putText(img, text, origin, size_px, to_bgr(color), -1, cv::LINE_AA, true);
    return;
  }
  cv::putText(img, to_ascii(text), origin, cv::FONT_HERSHEY_SIMPLEX, hershey_scale(size_px), to_bgr(color),
              hershey_thickness(size_px, weight), cv::LINE_AA);
}

void TextRenderer::draw_vertical(cv::Mat& img, std::string_view text, cv::Point center, int size_px, Color color,
                                 Weight weight) {
  if (text.empty()) return;
  // Render white-on-black horizontally, use it as coverage, rotate, and blend the colour in.
  const int w = width(text, size_px, weight) + 4;
  const int h = height(size_px) + 4;
  cv::Mat canvas(h, w, CV_8UC3, cv::Scalar::all(0));
  draw_baseline(canvas, std::string(text), {2, 2 + ascent(size_px)}, size_px, Color{255, 255, 255}, weight);
  cv::Mat coverage;
  cv::extractChannel(canvas, coverage, 0);
  cv::Mat rotated;
  cv::rotate(coverage, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(center.x - rotated.cols / 2, center.y - rotated.rows / 2, rotated.cols, rotated.rows);
  const cv::Rect visible = target & cv::Rect(0, 0, img.cols, img.rows);
  const cv::Vec3d ink(color.b, color.g, color.r);
  for (int r = visible.y; r < visible.y + visible.height; ++r) {
    for (int c = visible.x; c < visible.x + visible.width; ++c) {
      const double a = rotated.at<std::uint8_t>(r - target.y, c - target.x) / 255.0;
      if (a <= 0.0) continue;
      cv::Vec3b& px = img.at<cv::Vec3b>(r, c);
      for (int k = 0; k < 3; ++k) px[k] = cv::saturate_cast<std::uint8_t>(px[k] * (1.0 - a) + ink[k] * a);
    }
  }
}

}  // namespace fftune::plot::internal
