#pragma once
// Labels on images (stb_truetype with a DejaVu font from Debian's fonts-dejavu-core).
#include "core/image.h"

#include <glm/glm.hpp>
#include <string>

namespace pl {
// Draws text with its top-left corner at (x, y), `pixels` high, blended over the image. Without the font it
// draws nothing and returns false.
bool drawText(Image& image, int x, int y, const std::string& text, float pixels, glm::vec3 color);
} // namespace pl
