#pragma once
/// Labels in images: a 5 x 7 bitmap font (digits, lower-case letters, a few
/// signs; upper case is drawn as lower case) and the colour bar.
#include <string>

#include "gmnf/render/image.hpp"
#include "gmnf/render/rasterizer.hpp"

namespace gmnf {

/// Pixel size of `text` at `scale` (each font pixel a scale x scale square).
int text_width(const std::string& text, int scale);
int text_height(int scale);
/// Draws `text` with its top-left corner at (x, y); clipped to the image.
/// Characters the font lacks are drawn as a small box.
void draw_text(Image& image, int x, int y, const std::string& text, int scale, Rgb color);

/// Draws `bar` in the strip [x0, image.width) at the right of the image:
/// the label at the top, the ramp (max at the top), ticks and their values.
void draw_color_bar(Image& image, int x0, const ColorBar& bar);

/// Tick text: the shortest of %.3g-style forms ("0", "2.5", "0.0012", "1.5e+03").
std::string tick_text(double value);

}  // namespace gmnf
