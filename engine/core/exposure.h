#pragma once
// --exposure: the frame scaled by 2^EV before it is written or shown, or by a scale taken from the frame
// itself (docs/images.md, "Exposure"). The default, 0, leaves the lab's formula untouched.
#include "core/image.h"

#include <optional>
#include <string>

namespace pl {

struct Exposure {
    bool automatic = false;
    double ev = 0.0; // when not automatic
};

// "auto", or a number of stops such as "-2" or "1.5"; nothing for anything else.
std::optional<Exposure> parseExposure(const std::string& text);

// 2^EV; for auto, 0.8 over the 95th percentile of the luminance of the covered pixels (ids not
// kBackgroundId) that hold any light, so the same frame always gets the same scale, and 1 when none does.
double exposureScale(const Exposure& exposure, const Image& frame, const std::vector<uint32_t>& ids);

// The covered pixels' channels times `scale`; the background keeps its clear color.
void exposeImage(Image& image, const std::vector<uint32_t>& ids, double scale);

} // namespace pl
