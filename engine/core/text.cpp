#include "core/text.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <vector>

#define STB_TRUETYPE_IMPLEMENTATION
#define STBTT_STATIC
#include <stb/stb_truetype.h>

namespace pl {
namespace {

struct Font {
    std::vector<unsigned char> data;
    stbtt_fontinfo info{};
    bool ok = false;
};

const Font& font() {
    static Font loaded = [] {
        Font f;
        for (const char* path : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                 "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"}) {
            std::ifstream in(path, std::ios::binary);
            if (!in) continue;
            f.data.assign(std::istreambuf_iterator<char>(in), {});
            f.ok = stbtt_InitFont(&f.info, f.data.data(), 0) != 0;
            if (f.ok) break;
        }
        return f;
    }();
    return loaded;
}

} // namespace

bool drawText(Image& image, int x, int y, const std::string& text, float pixels, glm::vec3 color) {
    const Font& f = font();
    if (!f.ok) return false;
    float scale = stbtt_ScaleForPixelHeight(&f.info, pixels);
    int ascent, descent, gap;
    stbtt_GetFontVMetrics(&f.info, &ascent, &descent, &gap);
    int baseline = y + int(ascent * scale);
    float pen = float(x);
    for (size_t i = 0; i < text.size(); ++i) {
        int cp = (unsigned char)text[i];
        int advance, bearing;
        stbtt_GetCodepointHMetrics(&f.info, cp, &advance, &bearing);
        int x0, y0, x1, y1;
        stbtt_GetCodepointBitmapBox(&f.info, cp, scale, scale, &x0, &y0, &x1, &y1);
        int w = x1 - x0, h = y1 - y0;
        if (w > 0 && h > 0) {
            std::vector<unsigned char> glyph(size_t(w) * size_t(h));
            stbtt_MakeCodepointBitmap(&f.info, glyph.data(), w, h, w, scale, scale, cp);
            for (int gy = 0; gy < h; ++gy)
                for (int gx = 0; gx < w; ++gx) {
                    int px = int(pen) + int(bearing * scale) + gx, py = baseline + y0 + gy;
                    if (px < 0 || py < 0 || px >= int(image.width) || py >= int(image.height)) continue;
                    float a = glyph[size_t(gy) * size_t(w) + size_t(gx)] / 255.0f;
                    float* p = image.at(uint32_t(px), uint32_t(py));
                    for (int k = 0; k < 3; ++k)
                        p[k] = p[k] * (1 - a) + color[k] * a;
                }
        }
        pen += advance * scale;
        if (i + 1 < text.size())
            pen += scale * stbtt_GetCodepointKernAdvance(&f.info, cp, (unsigned char)text[i + 1]);
    }
    return true;
}

} // namespace pl
