#pragma once
// phonglab explain: one pixel's color taken apart in the lab's terms (docs/lighting.md, "Explaining a
// pixel"), as text for a student or as one JSON object for tools and tests.
#include "reference/reference.h"

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace pl {

struct PixelReport {
    std::string scenePath;
    FrameSettings settings;
    PixelExplanation reference;
    std::optional<glm::dvec3> gpu; // the GPU's float frame at the pixel, as render --float writes it
    double exposureScale = 1.0;    // applied to the reference's terms as to the GPU's frame
    // gpu is what a window shows (the viewer): 8 bits a channel, so it is held against the reference as the
    // window would store it, round(clamp(c, 0, 1) * 255) / 255.
    bool gpuIsWindow = false;
};

// A linear value as an 8-bit window stores it: quantize (image.h) per channel, over 255.
glm::dvec3 asWindowStores(const glm::dvec3& c);

nlohmann::json explainJson(const PixelReport& report);
std::string explainText(const PixelReport& report);

} // namespace pl
