#include "render/compare.h"
#include "core/exposure.h"
#include "core/text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pl {

glm::vec3 heat(float t) {
    t = std::clamp(t, 0.0f, 1.0f);
    return {std::clamp(3 * t, 0.0f, 1.0f), std::clamp(3 * t - 1, 0.0f, 1.0f),
            std::clamp(3 * t - 2, 0.0f, 1.0f)};
}

namespace {

void blit(Image& dst, const Image& src, uint32_t ox, uint32_t oy) {
    for (uint32_t y = 0; y < src.height; ++y)
        for (uint32_t x = 0; x < src.width; ++x)
            for (int k = 0; k < 3; ++k)
                dst.at(ox + x, oy + y)[k] = src.at(x, y)[k];
}

std::string format(const char* fmt, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

// A text label on a dark plate so it reads on any image.
void label(Image& img, int x, int y, const std::string& text, float size) {
    int w = int(text.size() * size * 0.55f) + 8, h = int(size * 1.3f);
    for (int py = y; py < y + h && py < int(img.height); ++py)
        for (int px = x; px < x + w && px < int(img.width); ++px)
            for (int k = 0; k < 3; ++k)
                img.at(uint32_t(px), uint32_t(py))[k] *= 0.35f;
    drawText(img, x + 4, y + int(size * 0.12f), text, size, glm::vec3(1.0f));
}

} // namespace

Image compareSheet(Renderer& renderer, const Scene& scene, const FrameSettings& settings) {
    const uint32_t W = settings.width, H = settings.height;
    const Interp order[3] = {Interp::Flat, Interp::Smooth, Interp::NoPerspective};
    Image panels[3];
    std::vector<uint32_t> ids[3];
    for (int i = 0; i < 3; ++i) {
        FrameSettings s = settings;
        s.variant.interp = order[i];
        GpuFrame frame = renderFrame(renderer, scene, s);
        requireFinite(frame.color, scene.path + ": the " + name(order[i]) + " panel");
        panels[i] = std::move(frame.color);
        ids[i] = std::move(frame.ids);
    }
    // One exposure for the three, taken from the smooth panel, so that they stay comparable.
    const double scale = exposureScale({settings.autoExposure, settings.exposureEv}, panels[1], ids[1]);
    for (int i = 0; i < 3; ++i)
        exposeImage(panels[i], ids[i], scale);
    Image sheet(W * 3, H * 2);
    float text = std::max(12.0f, H / 16.0f);
    for (int i = 0; i < 3; ++i) {
        blit(sheet, panels[i], W * uint32_t(i), 0);
        label(sheet, int(W) * i + 6, 6, name(order[i]), text);
    }
    // Differences against smooth, each on its own scale so that small ones still show.
    const Image& smooth = panels[1];
    for (int d = 0; d < 2; ++d) {
        const Image& other = panels[d == 0 ? 0 : 2];
        Image diff(W, H);
        float maxDiff = 0;
        std::vector<float> values(size_t(W) * H);
        for (size_t i = 0; i < values.size(); ++i) {
            float v = 0;
            for (int k = 0; k < 3; ++k)
                v = std::max(v, std::abs(other.rgb[i * 3 + size_t(k)] - smooth.rgb[i * 3 + size_t(k)]));
            values[i] = std::isfinite(v) ? v : 0.0f;
            maxDiff = std::max(maxDiff, values[i]);
        }
        for (size_t i = 0; i < values.size(); ++i) {
            glm::vec3 c = heat(maxDiff > 0 ? values[i] / maxDiff : 0.0f);
            for (int k = 0; k < 3; ++k)
                diff.rgb[i * 3 + size_t(k)] = c[k];
        }
        // The scale bar: the heat ramp from 0 to the panel's maximum.
        uint32_t barW = W / 3, barH = std::max(6u, H / 40), bx = W - barW - 10,
                 by = H - barH - uint32_t(text * 1.6f);
        for (uint32_t y = 0; y < barH; ++y)
            for (uint32_t x = 0; x < barW; ++x) {
                glm::vec3 c = heat(float(x) / float(barW - 1));
                for (int k = 0; k < 3; ++k)
                    diff.at(bx + x, by + y)[k] = c[k];
            }
        label(diff, int(bx) - 4, int(by + barH) + 2, "0 .. " + format("%.4f", maxDiff), text * 0.8f);
        blit(sheet, diff, W * uint32_t(d), H);
        label(sheet, int(W) * d + 6, int(H) + 6, d == 0 ? "|flat - smooth|" : "|noperspective - smooth|",
              text);
    }
    // Third bottom panel: what was rendered.
    std::string lines[] = {std::string("lighting: ") + name(settings.variant.lighting),
                           std::string("specular: ") + name(settings.variant.specular),
                           "heat: max channel |difference|, linear", "scale: per panel, 0 .. max"};
    for (int i = 0; i < 4; ++i)
        drawText(sheet, int(W) * 2 + 12, int(H) + 12 + int(text * 1.4f) * i, lines[i], text, glm::vec3(0.9f));
    return sheet;
}

} // namespace pl
