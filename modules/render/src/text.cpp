// A 5 x 7 bitmap font drawn by hand for labels, and the colour bar.
#include "gmnf/render/text.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace gmnf {
namespace {

struct Glyph {
  char c;
  const char* rows;  // 7 rows of 5 columns, '#' set
};

// clang-format off
const Glyph kGlyphs[] = {
  {'0', " ### #   ##  ### # ###  ##   # ### "},
  {'1', "  #   ##    #    #    #    #   ### "},
  {'2', " ### #   #    #   #   #   #   #####"},
  {'3', "#####   #   #     #     ##   # ### "},
  {'4', "   #   ##  # # #  # #####   #    # "},
  {'5', "######    ####     #    ##   # ### "},
  {'6', "  ##  #   #    #### #   ##   # ### "},
  {'7', "#####    #   #   #   #    #    #   "},
  {'8', " ### #   ##   # ### #   ##   # ### "},
  {'9', " ### #   ##   # ####    #   #  ##  "},
  {'.', "                          ##   ##  "},
  {',', "                     ##    #   #   "},
  {'-', "                ###                "},
  {'+', "       #    #  #####  #    #       "},
  {'=', "          #####     #####          "},
  {'(', "   #   #   #    #    #     #     # "},
  {')', " #     #     #    #    #   #   #   "},
  {'%', "##   ##  #   #   #   #   #  ##   ##"},
  {'/', "         #   #   #   #   #         "},
  {':', "      ##   ##        ##   ##       "},
  {'_', "                              #####"},
  {' ', "                                   "},
  {'a', "           ###     # #####   # ####"},
  {'b', "#    #    # ## ##  ##   ##   ##### "},
  {'c', "           ### #    #    #   # ### "},
  {'d', "    #    # ## ##  ###   ##   # ####"},
  {'e', "           ### #   #######     ### "},
  {'f', "  ##  #  # #   ###   #    #    #   "},
  {'g', "      #####   ##   # ####    # ### "},
  {'h', "#    #    # ## ##  ##   ##   ##   #"},
  {'i', "  #        ##    #    #    #   ### "},
  {'j', "   #        ##    #    # #  #  ##  "},
  {'k', "#    #    #  # # #  ##   # #  #  # "},
  {'l', " ##    #    #    #    #    #   ### "},
  {'m', "          ## # # # ## # ##   ##   #"},
  {'n', "          # ## ##  ##   ##   ##   #"},
  {'o', "           ### #   ##   ##   # ### "},
  {'p', "     #### #   ##   ##### #    #    "},
  {'q', "      ## ##  ###   # ####    #    #"},
  {'r', "          # ## ##  ##    #    #    "},
  {'s', "           #####     ###     ##### "},
  {'t', " #    #   ###   #    #    #  #  ## "},
  {'u', "          #   ##   ##   ##  ## ## #"},
  {'v', "          #   ##   ##   # # #   #  "},
  {'w', "          #   ##   ## # ## # # # # "},
  {'x', "          #   # # #   #   # # #   #"},
  {'y', "     #   ##   ##   # ####    # ### "},
  {'z', "          #####   #   #   #   #####"},
};
// clang-format on

const char* glyph_rows(char c) {
  const char lower = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const Glyph& g : kGlyphs)
    if (g.c == lower) return g.rows;
  return nullptr;
}

void fill_rect(Image& image, int x0, int y0, int w, int h, Rgb color) {
  for (int y = std::max(0, y0); y < std::min(image.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x0 + w); ++x) image.set(x, y, color);
}

}  // namespace

int text_width(const std::string& text, int scale) {
  return text.empty() ? 0 : static_cast<int>(text.size()) * 6 * scale - scale;
}
int text_height(int scale) {
  return 7 * scale;
}

void draw_text(Image& image, int x, int y, const std::string& text, int scale, Rgb color) {
  for (std::size_t n = 0; n < text.size(); ++n) {
    const int gx = x + static_cast<int>(n) * 6 * scale;
    const char* rows = glyph_rows(text[n]);
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 5; ++c) {
        const bool on = rows ? rows[5 * r + c] == '#' : (r == 1 || r == 6 || c == 0 || c == 4) && r >= 1;
        if (on) fill_rect(image, gx + c * scale, y + r * scale, scale, scale, color);
      }
  }
}

std::string tick_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

void draw_color_bar(Image& image, int x0, const ColorBar& bar) {
  if (bar.ramp.size() < 2 || x0 >= image.width) return;
  const int scale = std::max(1, image.height / 384);
  const Rgb ink = {30, 30, 30};
  const int strip = image.width - x0;
  const int top = image.height / 8, bottom = image.height - image.height / 8;
  const int bar_x = x0 + 6 * scale, bar_w = 14 * scale;
  // The label above the bar, split at spaces when it is wider than the strip.
  std::vector<std::string> lines;
  std::string line, word;
  auto flush_word = [&] {
    if (word.empty()) return;
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(candidate, scale) > strip - 4 * scale) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
    word.clear();
  };
  for (char c : bar.label + " ") {
    if (c == ' ')
      flush_word();
    else
      word += c;
  }
  if (!line.empty()) lines.push_back(line);
  const int line_h = text_height(scale) + 3 * scale;
  int y = top - static_cast<int>(lines.size()) * line_h - 5 * scale;
  for (const std::string& l : lines) {
    draw_text(image, x0 + 2 * scale, std::max(0, y), l, scale, ink);
    y += line_h;
  }
  const int h = bottom - top;
  for (int r = 0; r < h; ++r) {
    const double t = 1.0 - static_cast<double>(r) / std::max(1, h - 1);  // max at the top
    const double x = t * static_cast<double>(bar.ramp.size() - 1);
    const std::size_t i = std::min(bar.ramp.size() - 2, static_cast<std::size_t>(x));
    const double u = x - static_cast<double>(i);
    Rgb c;
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<std::uint8_t>(std::lround(bar.ramp[i][k] + u * (bar.ramp[i + 1][k] - bar.ramp[i][k])));
    fill_rect(image, bar_x, top + r, bar_w, 1, c);
  }
  // Frame, ticks and values.
  fill_rect(image, bar_x - 1, top - 1, bar_w + 2, 1, ink);
  fill_rect(image, bar_x - 1, bottom, bar_w + 2, 1, ink);
  fill_rect(image, bar_x - 1, top - 1, 1, h + 2, ink);
  fill_rect(image, bar_x + bar_w, top - 1, 1, h + 2, ink);
  for (int k = 0; k <= 4; ++k) {
    const double t = k / 4.0;
    const int ty = bottom - 1 - static_cast<int>(std::lround(t * (h - 1)));
    fill_rect(image, bar_x + bar_w, ty, 4 * scale, std::max(1, scale / 2 + 1), ink);
    const std::string text = tick_text(bar.min_value + t * (bar.max_value - bar.min_value));
    draw_text(image, bar_x + bar_w + 6 * scale, ty - text_height(scale) / 2, text, scale, ink);
  }
}

}  // namespace gmnf
