#include "core/exposure.h"
#include "core/shading.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace pl {

std::optional<Exposure> parseExposure(const std::string& text) {
    Exposure e;
    if (text == "auto") {
        e.automatic = true;
        return e;
    }
    char* end = nullptr;
    e.ev = std::strtod(text.c_str(), &end);
    if (text.empty() || *end || !std::isfinite(e.ev) || std::abs(e.ev) > 64) return std::nullopt;
    return e;
}

double exposureScale(const Exposure& exposure, const Image& frame, const std::vector<uint32_t>& ids) {
    if (!exposure.automatic) return std::exp2(exposure.ev);
    std::vector<double> luminance;
    luminance.reserve(frame.rgb.size() / 3);
    for (size_t p = 0, i = 0; i + 2 < frame.rgb.size(); ++p, i += 3) {
        if (p < ids.size() && ids[p] == kBackgroundId) continue;
        double y = 0.2126 * frame.rgb[i] + 0.7152 * frame.rgb[i + 1] + 0.0722 * frame.rgb[i + 2];
        if (std::isfinite(y) && y > 0) luminance.push_back(y);
    }
    if (luminance.empty()) return 1.0;
    auto at = luminance.begin() + std::ptrdiff_t(double(luminance.size() - 1) * 0.95);
    std::nth_element(luminance.begin(), at, luminance.end());
    return 0.8 / *at;
}

void exposeImage(Image& image, const std::vector<uint32_t>& ids, double scale) {
    if (scale == 1.0) return;
    for (size_t p = 0; p * 3 + 2 < image.rgb.size(); ++p)
        if (p >= ids.size() || ids[p] != kBackgroundId)
            for (size_t k = 0; k < 3; ++k)
                image.rgb[p * 3 + k] = float(double(image.rgb[p * 3 + k]) * scale);
}

} // namespace pl
