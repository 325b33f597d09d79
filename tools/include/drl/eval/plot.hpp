#pragma once
// A minimal raster plotting canvas: anti-aliased lines and discs, a built-in 5x7 bitmap font
// (digits, letters, the punctuation axis labels need, plus the degree, plus-minus and micro
// signs), and axes with "nice" tick labels. It exists so evaluation plots can be produced by a
// header-only library without a plotting or image dependency; the PNG encoding is in
// png_writer.hpp.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "drl/eval/png_writer.hpp"

namespace drl::eval {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

namespace colors {
inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kGrid{225, 225, 225};
inline constexpr Rgb kAxis{60, 60, 60};
inline constexpr Rgb kBlue{31, 100, 200};  // estimate (the paper's figures draw DRL in blue)
inline constexpr Rgb kGreen{30, 160, 60};  // ground truth (green in the paper's figures)
inline constexpr Rgb kRed{205, 45, 40};
inline constexpr Rgb kOrange{230, 130, 20};
}  // namespace colors

namespace font {

/// Glyph rows, top to bottom: 7 rows above the baseline, then 2 descender rows (defaulting to
/// blank). '#' is ink. Drawn for this library, one cell is 5 x 9 pixels.
struct GlyphSource {
  char32_t code;
  const char* rows;
};

// clang-format off
inline constexpr GlyphSource kGlyphs[] = {
  {U' ', "..... ..... ..... ..... ..... ..... ....."},
  {U'!', "..#.. ..#.. ..#.. ..#.. ..#.. ..... ..#.."},
  {U'"', ".#.#. .#.#. ..... ..... ..... ..... ....."},
  {U'#', ".#.#. .#.#. ##### .#.#. ##### .#.#. .#.#."},
  {U'%', "##... ##..# ...#. ..#.. .#... #..## ...##"},
  {U'&', ".##.. #..#. #.#.. .#... #.#.# #..#. .##.#"},
  {U'\'', "..#.. ..#.. ..... ..... ..... ..... ....."},
  {U'(', "...#. ..#.. .#... .#... .#... ..#.. ...#."},
  {U')', ".#... ..#.. ...#. ...#. ...#. ..#.. .#..."},
  {U'*', "..... ..#.. #.#.# .###. #.#.# ..#.. ....."},
  {U'+', "..... ..#.. ..#.. ##### ..#.. ..#.. ....."},
  {U',', "..... ..... ..... ..... ..... .##.. .##.. ..#.. .#..."},
  {U'-', "..... ..... ..... ##### ..... ..... ....."},
  {U'.', "..... ..... ..... ..... ..... .##.. .##.."},
  {U'/', "..... ....# ...#. ..#.. .#... #.... ....."},
  {U'0', ".###. #...# #..## #.#.# ##..# #...# .###."},
  {U'1', "..#.. .##.. ..#.. ..#.. ..#.. ..#.. .###."},
  {U'2', ".###. #...# ....# ...#. ..#.. .#... #####"},
  {U'3', ".###. #...# ....# ..##. ....# #...# .###."},
  {U'4', "...#. ..##. .#.#. #..#. ##### ...#. ...#."},
  {U'5', "##### #.... ####. ....# ....# #...# .###."},
  {U'6', "..##. .#... #.... ####. #...# #...# .###."},
  {U'7', "##### ....# ...#. ..#.. .#... .#... .#..."},
  {U'8', ".###. #...# #...# .###. #...# #...# .###."},
  {U'9', ".###. #...# #...# .#### ....# ...#. .##.."},
  {U':', "..... .##.. .##.. ..... .##.. .##.. ....."},
  {U';', "..... .##.. .##.. ..... .##.. .##.. ..#.. .#..."},
  {U'<', "...#. ..#.. .#... #.... .#... ..#.. ...#."},
  {U'=', "..... ..... ##### ..... ##### ..... ....."},
  {U'>', ".#... ..#.. ...#. ....# ...#. ..#.. .#..."},
  {U'?', ".###. #...# ....# ...#. ..#.. ..... ..#.."},
  {U'A', ".###. #...# #...# ##### #...# #...# #...#"},
  {U'B', "####. #...# #...# ####. #...# #...# ####."},
  {U'C', ".###. #...# #.... #.... #.... #...# .###."},
  {U'D', "####. #...# #...# #...# #...# #...# ####."},
  {U'E', "##### #.... #.... ####. #.... #.... #####"},
  {U'F', "##### #.... #.... ####. #.... #.... #...."},
  {U'G', ".###. #...# #.... #.### #...# #...# .####"},
  {U'H', "#...# #...# #...# ##### #...# #...# #...#"},
  {U'I', ".###. ..#.. ..#.. ..#.. ..#.. ..#.. .###."},
  {U'J', "..### ...#. ...#. ...#. ...#. #..#. .##.."},
  {U'K', "#...# #..#. #.#.. ##... #.#.. #..#. #...#"},
  {U'L', "#.... #.... #.... #.... #.... #.... #####"},
  {U'M', "#...# ##.## #.#.# #.#.# #...# #...# #...#"},
  {U'N', "#...# #...# ##..# #.#.# #..## #...# #...#"},
  {U'O', ".###. #...# #...# #...# #...# #...# .###."},
  {U'P', "####. #...# #...# ####. #.... #.... #...."},
  {U'Q', ".###. #...# #...# #...# #.#.# #..#. .##.#"},
  {U'R', "####. #...# #...# ####. #.#.. #..#. #...#"},
  {U'S', ".###. #...# #.... .###. ....# #...# .###."},
  {U'T', "##### ..#.. ..#.. ..#.. ..#.. ..#.. ..#.."},
  {U'U', "#...# #...# #...# #...# #...# #...# .###."},
  {U'V', "#...# #...# #...# #...# #...# .#.#. ..#.."},
  {U'W', "#...# #...# #...# #.#.# #.#.# #.#.# .#.#."},
  {U'X', "#...# #...# .#.#. ..#.. .#.#. #...# #...#"},
  {U'Y', "#...# #...# .#.#. ..#.. ..#.. ..#.. ..#.."},
  {U'Z', "##### ....# ...#. ..#.. .#... #.... #####"},
  {U'[', ".###. .#... .#... .#... .#... .#... .###."},
  {U'\\', "..... #.... .#... ..#.. ...#. ....# ....."},
  {U']', ".###. ...#. ...#. ...#. ...#. ...#. .###."},
  {U'^', "..#.. .#.#. #...# ..... ..... ..... ....."},
  {U'_', "..... ..... ..... ..... ..... ..... #####"},
  {U'a', "..... ..... .###. ....# .#### #...# .####"},
  {U'b', "#.... #.... #.##. ##..# #...# #...# ####."},
  {U'c', "..... ..... .###. #.... #.... #...# .###."},
  {U'd', "....# ....# .##.# #..## #...# #...# .####"},
  {U'e', "..... ..... .###. #...# ##### #.... .###."},
  {U'f', "..##. .#..# .#... ###.. .#... .#... .#..."},
  {U'g', "..... ..... .#### #...# #...# #...# .#### ....# .###."},
  {U'h', "#.... #.... #.##. ##..# #...# #...# #...#"},
  {U'i', "..#.. ..... .##.. ..#.. ..#.. ..#.. .###."},
  {U'j', "...#. ..... ..##. ...#. ...#. ...#. ...#. #..#. .##.."},
  {U'k', "#.... #.... #..#. #.#.. ##... #.#.. #..#."},
  {U'l', ".##.. ..#.. ..#.. ..#.. ..#.. ..#.. .###."},
  {U'm', "..... ..... ##.#. #.#.# #.#.# #.#.# #.#.#"},
  {U'n', "..... ..... #.##. ##..# #...# #...# #...#"},
  {U'o', "..... ..... .###. #...# #...# #...# .###."},
  {U'p', "..... ..... ####. #...# #...# #...# ####. #.... #...."},
  {U'q', "..... ..... .#### #...# #...# #...# .#### ....# ....#"},
  {U'r', "..... ..... #.##. ##..# #.... #.... #...."},
  {U's', "..... ..... .###. #.... .###. ....# ####."},
  {U't', ".#... .#... ###.. .#... .#... .#..# ..##."},
  {U'u', "..... ..... #...# #...# #...# #..## .##.#"},
  {U'v', "..... ..... #...# #...# #...# .#.#. ..#.."},
  {U'w', "..... ..... #...# #...# #.#.# #.#.# .#.#."},
  {U'x', "..... ..... #...# .#.#. ..#.. .#.#. #...#"},
  {U'y', "..... ..... #...# #...# #...# #...# .#### ....# .###."},
  {U'z', "..... ..... ##### ...#. ..#.. .#... #####"},
  {U'|', "..#.. ..#.. ..#.. ..#.. ..#.. ..#.. ..#.. ..#.."},
  {U'~', "..... ..... .#... #.#.# ...#. ..... ....."},
  {U'\u00b0', ".##.. #..#. #..#. .##.. ..... ..... ....."},  // degree sign
  {U'\u00b1', "..#.. ..#.. ##### ..#.. ..#.. ..... #####"},  // plus-minus sign
  {U'\u00b5', "..... ..... #...# #...# #...# #..## ###.# #.... #...."},  // micro sign
};
// clang-format on

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphRows = 9;  // 7 above the baseline + 2 descender rows
inline constexpr int kCapHeight = 7;
inline constexpr int kAdvance = 6;  // glyph + one column of spacing

using Bitmap = std::array<std::uint8_t, kGlyphRows>;  // bit 4 = leftmost column

inline const std::map<char32_t, Bitmap>& glyphs() {
  static const std::map<char32_t, Bitmap> table = [] {
    std::map<char32_t, Bitmap> t;
    for (const GlyphSource& g : kGlyphs) {
      Bitmap b{};
      int row = 0;
      int col = 0;
      for (const char* p = g.rows; *p != '\0' && row < kGlyphRows; ++p) {
        if (*p == ' ') {
          ++row;
          col = 0;
          continue;
        }
        if (*p == '#')
          b[static_cast<std::size_t>(row)] |= static_cast<std::uint8_t>(1U << (4 - col));
        ++col;
      }
      t[g.code] = b;
    }
    return t;
  }();
  return table;
}

/// Glyph of a code point; unknown characters render as a hollow box so they are noticed.
inline Bitmap glyph(char32_t c) {
  const auto& t = glyphs();
  const auto it = t.find(c);
  if (it != t.end()) return it->second;
  return Bitmap{0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F, 0, 0};
}

/// Decodes UTF-8 (1 to 3 byte sequences; enough for the Latin-1 signs of the font).
inline std::u32string decodeUtf8(const std::string& s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out.push_back(c);
      i += 1;
    } else if ((c & 0xE0) == 0xC0 && i + 1 < s.size()) {
      out.push_back(((c & 0x1FU) << 6) | (static_cast<unsigned char>(s[i + 1]) & 0x3FU));
      i += 2;
    } else if ((c & 0xF0) == 0xE0 && i + 2 < s.size()) {
      out.push_back(((c & 0x0FU) << 12) | ((static_cast<unsigned char>(s[i + 1]) & 0x3FU) << 6) |
                    (static_cast<unsigned char>(s[i + 2]) & 0x3FU));
      i += 3;
    } else {
      out.push_back(U'?');
      i += 1;
    }
  }
  return out;
}

}  // namespace font

/// Where a text's reference point lies on the text box (cap height, no descenders).
enum class Anchor { Start, Middle, End };

/// RGB raster, origin top-left, x to the right, y down; coordinates are continuous pixel units
/// with pixel (x, y) covering [x, x+1) x [y, y+1).
class Canvas {
 public:
  Canvas(int width, int height, Rgb background = colors::kWhite) : width_(width), height_(height) {
    if (width <= 0 || height <= 0) throw Error("canvas size must be positive");
    pixels_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
    for (std::size_t i = 0; i < pixels_.size(); i += 3) {
      pixels_[i] = background.r;
      pixels_[i + 1] = background.g;
      pixels_[i + 2] = background.b;
    }
    resetClip();
  }

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<std::uint8_t>& rgb() const { return pixels_; }

  /// Drawing is restricted to [x0, x1) x [y0, y1) (intersected with the canvas).
  void setClip(int x0, int y0, int x1, int y1) {
    clip_ = {std::max(0, x0), std::max(0, y0), std::min(width_, x1), std::min(height_, y1)};
  }
  void resetClip() { clip_ = {0, 0, width_, height_}; }

  Rgb get(int x, int y) const {
    const std::size_t i = index(x, y);
    return {pixels_[i], pixels_[i + 1], pixels_[i + 2]};
  }

  /// Blends colour c over pixel (x, y) with opacity alpha in [0, 1]; ignores clipped pixels.
  void blend(int x, int y, Rgb c, double alpha = 1.0) {
    if (x < clip_[0] || y < clip_[1] || x >= clip_[2] || y >= clip_[3] || alpha <= 0.0) return;
    alpha = std::min(alpha, 1.0);
    const std::size_t i = index(x, y);
    const auto mix = [alpha](std::uint8_t dst, std::uint8_t src) {
      return static_cast<std::uint8_t>(std::lround(dst + alpha * (src - dst)));
    };
    pixels_[i] = mix(pixels_[i], c.r);
    pixels_[i + 1] = mix(pixels_[i + 1], c.g);
    pixels_[i + 2] = mix(pixels_[i + 2], c.b);
  }

  void fillRect(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = std::max(y0, clip_[1]); y < std::min(y1, clip_[3]); ++y) {
      for (int x = std::max(x0, clip_[0]); x < std::min(x1, clip_[2]); ++x) blend(x, y, c);
    }
  }

  /// Anti-aliased segment of the given width: each pixel is covered by how far its centre lies
  /// inside the stroke (distance to the segment vs half width), a cheap area approximation.
  void line(double x0, double y0, double x1, double y1, Rgb c, double width = 1.0) {
    const double hw = 0.5 * width;
    const int bx0 = std::max(clip_[0], static_cast<int>(std::floor(std::min(x0, x1) - hw - 1)));
    const int by0 = std::max(clip_[1], static_cast<int>(std::floor(std::min(y0, y1) - hw - 1)));
    const int bx1 = std::min(clip_[2] - 1, static_cast<int>(std::ceil(std::max(x0, x1) + hw + 1)));
    const int by1 = std::min(clip_[3] - 1, static_cast<int>(std::ceil(std::max(y0, y1) + hw + 1)));
    const double dx = x1 - x0;
    const double dy = y1 - y0;
    const double len2 = dx * dx + dy * dy;
    for (int y = by0; y <= by1; ++y) {
      for (int x = bx0; x <= bx1; ++x) {
        const double px = x + 0.5 - x0;
        const double py = y + 0.5 - y0;
        const double u = len2 > 0.0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
        const double d = std::hypot(px - u * dx, py - u * dy);
        blend(x, y, c, std::clamp(hw + 0.5 - d, 0.0, 1.0));
      }
    }
  }

  void polyline(const std::vector<std::pair<double, double>>& pts, Rgb c, double width = 1.0) {
    for (std::size_t i = 1; i < pts.size(); ++i) {
      line(pts[i - 1].first, pts[i - 1].second, pts[i].first, pts[i].second, c, width);
    }
  }

  /// Anti-aliased filled disc.
  void disc(double cx, double cy, double radius, Rgb c) {
    for (int y = static_cast<int>(std::floor(cy - radius - 1));
         y <= static_cast<int>(std::ceil(cy + radius + 1)); ++y) {
      for (int x = static_cast<int>(std::floor(cx - radius - 1));
           x <= static_cast<int>(std::ceil(cx + radius + 1)); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        blend(x, y, c, std::clamp(radius + 0.5 - d, 0.0, 1.0));
      }
    }
  }

  void circle(double cx, double cy, double radius, Rgb c, double width = 1.0) {
    for (int y = static_cast<int>(std::floor(cy - radius - width - 1));
         y <= static_cast<int>(std::ceil(cy + radius + width + 1)); ++y) {
      for (int x = static_cast<int>(std::floor(cx - radius - width - 1));
           x <= static_cast<int>(std::ceil(cx + radius + width + 1)); ++x) {
        const double d = std::abs(std::hypot(x + 0.5 - cx, y + 0.5 - cy) - radius);
        blend(x, y, c, std::clamp(0.5 * width + 0.5 - d, 0.0, 1.0));
      }
    }
  }

  static int textWidth(const std::string& s, int scale = 2) {
    const auto n = static_cast<int>(font::decodeUtf8(s).size());
    return n == 0 ? 0 : (n * font::kAdvance - 1) * scale;
  }
  static int textHeight(int scale = 2) { return font::kCapHeight * scale; }

  /// Horizontal text; (x, y) is placed on the text box (cap height) according to the anchors.
  void text(double x, double y, const std::string& s, Rgb c, int scale = 2,
            Anchor h = Anchor::Start, Anchor v = Anchor::Start) {
    const int left = static_cast<int>(std::lround(x - fraction(h) * textWidth(s, scale)));
    const int top = static_cast<int>(std::lround(y - fraction(v) * textHeight(scale)));
    int pen = left;
    for (char32_t ch : font::decodeUtf8(s)) {
      const font::Bitmap g = font::glyph(ch);
      for (int row = 0; row < font::kGlyphRows; ++row) {
        for (int col = 0; col < font::kGlyphWidth; ++col) {
          if ((g[static_cast<std::size_t>(row)] >> (4 - col)) & 1U) {
            fillRect(pen + col * scale, top + row * scale, pen + (col + 1) * scale,
                     top + (row + 1) * scale, c);
          }
        }
      }
      pen += font::kAdvance * scale;
    }
  }

  /// Text rotated 90 degrees counter-clockwise (reads bottom to top), for y-axis labels; the
  /// anchors refer to the rotated box: h along the text (upwards), v across it.
  void textVertical(double x, double y, const std::string& s, Rgb c, int scale = 2,
                    Anchor h = Anchor::Middle, Anchor v = Anchor::Middle) {
    const int bottom = static_cast<int>(std::lround(y + fraction(h) * textWidth(s, scale)));
    const int left = static_cast<int>(std::lround(x - fraction(v) * textHeight(scale)));
    int pen = bottom;
    for (char32_t ch : font::decodeUtf8(s)) {
      const font::Bitmap g = font::glyph(ch);
      for (int row = 0; row < font::kGlyphRows; ++row) {
        for (int col = 0; col < font::kGlyphWidth; ++col) {
          if ((g[static_cast<std::size_t>(row)] >> (4 - col)) & 1U) {
            // Glyph column -> upwards, glyph row -> rightwards.
            fillRect(left + row * scale, pen - (col + 1) * scale, left + (row + 1) * scale,
                     pen - col * scale, c);
          }
        }
      }
      pen -= font::kAdvance * scale;
    }
  }

  void writePng(const std::string& path) const { eval::writePng(path, width_, height_, pixels_); }

 private:
  static double fraction(Anchor a) {
    return a == Anchor::Start ? 0.0 : (a == Anchor::Middle ? 0.5 : 1.0);
  }
  std::size_t index(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
            static_cast<std::size_t>(x)) *
           3;
  }

  int width_;
  int height_;
  std::vector<std::uint8_t> pixels_;
  std::array<int, 4> clip_{};
};

/// Tick positions at a "nice" step (1, 2 or 5 times a power of ten) giving about target ticks
/// inside [lo, hi], the usual choice of plotting libraries (Heckbert, Graphics Gems, 1990).
struct Ticks {
  std::vector<double> values;
  double step = 1.0;
  int decimals = 0;  ///< digits after the point that label every tick distinctly
};

inline Ticks niceTicks(double lo, double hi, int target = 6) {
  Ticks t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    t.values = {lo};
    return t;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  t.step = (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * mag;
  t.decimals = std::max(0, -static_cast<int>(std::floor(std::log10(t.step) + 1e-9)));
  for (double v = std::ceil(lo / t.step - 1e-9) * t.step; v <= hi + 1e-9 * t.step; v += t.step) {
    t.values.push_back(std::abs(v) < 1e-12 * t.step ? 0.0 : v);
  }
  return t;
}

inline std::string formatNumber(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  // "-0.0" would read as a distinct value next to "0.0".
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

/// At least `digits` significant digits (and at most 6 decimals), e.g. 12.5, 0.470, 0.000300.
inline std::string formatSignificant(double v, int digits = 3) {
  if (!std::isfinite(v)) return "n/a";
  const int magnitude = v == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(std::abs(v))));
  return formatNumber(v, std::clamp(digits - 1 - magnitude, 0, 6));
}

/// A plot box on a canvas mapping data coordinates to pixels (y up).
class Axes {
 public:
  Axes(Canvas& canvas, int x0, int y0, int x1, int y1, double xmin, double xmax, double ymin,
       double ymax)
      : canvas_(canvas), x0_(x0), y0_(y0), x1_(x1), y1_(y1) {
    setRange(xmin, xmax, ymin, ymax);
  }

  void setRange(double xmin, double xmax, double ymin, double ymax) {
    // A degenerate range (constant data) still needs a visible span.
    if (!(xmax > xmin)) {
      xmin -= 0.5;
      xmax += 0.5;
    }
    if (!(ymax > ymin)) {
      ymin -= 0.5;
      ymax += 0.5;
    }
    xmin_ = xmin;
    xmax_ = xmax;
    ymin_ = ymin;
    ymax_ = ymax;
  }

  /// Widens the smaller range so one data unit spans as many pixels in x as in y (maps and
  /// trajectories must not be distorted).
  void equalAspect() {
    const double sx = (x1_ - x0_) / (xmax_ - xmin_);
    const double sy = (y1_ - y0_) / (ymax_ - ymin_);
    if (sx > sy) {
      const double half = 0.5 * (x1_ - x0_) / sy;
      const double c = 0.5 * (xmin_ + xmax_);
      xmin_ = c - half;
      xmax_ = c + half;
    } else {
      const double half = 0.5 * (y1_ - y0_) / sx;
      const double c = 0.5 * (ymin_ + ymax_);
      ymin_ = c - half;
      ymax_ = c + half;
    }
  }

  double px(double x) const { return x0_ + (x - xmin_) / (xmax_ - xmin_) * (x1_ - x0_); }
  double py(double y) const { return y1_ - (y - ymin_) / (ymax_ - ymin_) * (y1_ - y0_); }
  /// Data coordinates of a pixel centre.
  double dataX(int col) const { return xmin_ + (col + 0.5 - x0_) / (x1_ - x0_) * (xmax_ - xmin_); }
  double dataY(int row) const { return ymin_ + (y1_ - row - 0.5) / (y1_ - y0_) * (ymax_ - ymin_); }

  int left() const { return x0_; }
  int top() const { return y0_; }
  int right() const { return x1_; }
  int bottom() const { return y1_; }
  double xmin() const { return xmin_; }
  double xmax() const { return xmax_; }
  double ymin() const { return ymin_; }
  double ymax() const { return ymax_; }
  Canvas& canvas() { return canvas_; }

  /// Grid lines at the ticks (drawn first, under the data).
  void grid(Rgb c = colors::kGrid) {
    clipToBox();
    for (double v : niceTicks(xmin_, xmax_, xTickTarget()).values) {
      canvas_.line(std::round(px(v)) + 0.5, y0_, std::round(px(v)) + 0.5, y1_, c, 1.0);
    }
    for (double v : niceTicks(ymin_, ymax_, yTickTarget()).values) {
      canvas_.line(x0_, std::round(py(v)) + 0.5, x1_, std::round(py(v)) + 0.5, c, 1.0);
    }
    canvas_.resetClip();
  }

  /// Frame, tick marks, tick labels and axis labels (drawn last, over the data).
  void frame(const std::string& xlabel, const std::string& ylabel, int scale = 2) {
    canvas_.resetClip();
    const Rgb c = colors::kAxis;
    canvas_.fillRect(x0_ - 1, y0_ - 1, x1_ + 1, y0_, c);
    canvas_.fillRect(x0_ - 1, y1_, x1_ + 1, y1_ + 1, c);
    canvas_.fillRect(x0_ - 1, y0_ - 1, x0_, y1_ + 1, c);
    canvas_.fillRect(x1_, y0_ - 1, x1_ + 1, y1_ + 1, c);
    const Ticks xt = niceTicks(xmin_, xmax_, xTickTarget());
    for (double v : xt.values) {
      const int x = static_cast<int>(std::round(px(v)));
      canvas_.fillRect(x, y1_, x + 1, y1_ + 6, c);
      canvas_.text(x + 0.5, y1_ + 10, formatNumber(v, xt.decimals), colors::kBlack, scale,
                   Anchor::Middle, Anchor::Start);
    }
    const Ticks yt = niceTicks(ymin_, ymax_, yTickTarget());
    int widest = 0;
    for (double v : yt.values) {
      const int y = static_cast<int>(std::round(py(v)));
      const std::string label = formatNumber(v, yt.decimals);
      widest = std::max(widest, Canvas::textWidth(label, scale));
      canvas_.fillRect(x0_ - 6, y, x0_, y + 1, c);
      canvas_.text(x0_ - 10, y + 0.5, label, colors::kBlack, scale, Anchor::End, Anchor::Middle);
    }
    if (!xlabel.empty()) {
      canvas_.text(0.5 * (x0_ + x1_), y1_ + 16 + Canvas::textHeight(scale) + 6, xlabel,
                   colors::kBlack, scale, Anchor::Middle, Anchor::Start);
    }
    if (!ylabel.empty()) {
      canvas_.textVertical(x0_ - 16 - widest - Canvas::textHeight(scale), 0.5 * (y0_ + y1_), ylabel,
                           colors::kBlack, scale, Anchor::Middle, Anchor::Start);
    }
  }

  /// Data polyline clipped to the box; a NaN coordinate breaks the line.
  void plot(const std::vector<double>& xs, const std::vector<double>& ys, Rgb c,
            double width = 2.0) {
    clipToBox();
    std::vector<std::pair<double, double>> run;
    for (std::size_t i = 0; i < std::min(xs.size(), ys.size()); ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) {
        canvas_.polyline(run, c, width);
        run.clear();
        continue;
      }
      run.emplace_back(px(xs[i]), py(ys[i]));
    }
    canvas_.polyline(run, c, width);
    canvas_.resetClip();
  }

  void points(const std::vector<double>& xs, const std::vector<double>& ys, Rgb c,
              double radius = 2.0) {
    clipToBox();
    for (std::size_t i = 0; i < std::min(xs.size(), ys.size()); ++i) {
      if (std::isfinite(xs[i]) && std::isfinite(ys[i]))
        canvas_.disc(px(xs[i]), py(ys[i]), radius, c);
    }
    canvas_.resetClip();
  }

  /// Legend box in the top-right corner of the plot box: a line sample and a label per entry.
  void legend(const std::vector<std::pair<std::string, Rgb>>& entries, int scale = 2) {
    if (entries.empty()) return;
    int widest = 0;
    for (const auto& e : entries) widest = std::max(widest, Canvas::textWidth(e.first, scale));
    const int row = Canvas::textHeight(scale) + 10;
    const int w = widest + 60;
    const int h = static_cast<int>(entries.size()) * row + 10;
    const int bx = x1_ - w - 10;
    const int by = y0_ + 10;
    canvas_.resetClip();
    canvas_.fillRect(bx, by, bx + w, by + h, colors::kWhite);
    canvas_.fillRect(bx, by, bx + w, by + 1, colors::kAxis);
    canvas_.fillRect(bx, by + h - 1, bx + w, by + h, colors::kAxis);
    canvas_.fillRect(bx, by, bx + 1, by + h, colors::kAxis);
    canvas_.fillRect(bx + w - 1, by, bx + w, by + h, colors::kAxis);
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const double cy = by + 5 + static_cast<double>(i) * row + 0.5 * row;
      canvas_.line(bx + 10, cy, bx + 40, cy, entries[i].second, 3.0);
      canvas_.text(bx + 50, cy, entries[i].first, colors::kBlack, scale, Anchor::Start,
                   Anchor::Middle);
    }
  }

  void clipToBox() { canvas_.setClip(x0_, y0_, x1_, y1_); }

 private:
  int xTickTarget() const { return std::max(2, (x1_ - x0_) / 110); }
  int yTickTarget() const { return std::max(2, (y1_ - y0_) / 60); }

  Canvas& canvas_;
  int x0_;
  int y0_;
  int x1_;
  int y1_;
  double xmin_ = 0.0;
  double xmax_ = 1.0;
  double ymin_ = 0.0;
  double ymax_ = 1.0;
};

}  // namespace drl::eval
