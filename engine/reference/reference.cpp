#include "reference/reference.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <thread>

namespace pl {
namespace {

using glm::dvec3;

// 0^0 = 1 and never pow of a negative base (docs/lighting.md).
double powz(double x, double n) {
    if (n == 0.0) return 1.0;
    if (x <= 0.0) return 0.0;
    return std::pow(x, n);
}

// ---- BVH
// ---------------------------------------------------------------------------------------------------

struct Box {
    dvec3 lo{INFINITY}, hi{-INFINITY};
    void grow(const dvec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void grow(const Box& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
};

struct BvhNode {
    Box box;
    uint32_t first = 0, count = 0; // leaf: triangles order[first, first + count)
    uint32_t left = 0, right = 0;  // inner: children
};

struct Bvh {
    std::vector<BvhNode> nodes;
    std::vector<uint32_t> order;
};

Bvh buildBvh(const Scene& scene, const std::vector<bool>& skip) {
    Bvh bvh;
    size_t n = scene.triangleCount();
    std::vector<Box> boxes(n);
    std::vector<dvec3> centers(n);
    for (size_t t = 0; t < n; ++t) {
        if (skip[t]) continue;
        for (int k = 0; k < 3; ++k)
            boxes[t].grow(scene.positions[scene.indices[3 * t + size_t(k)]]);
        centers[t] = (boxes[t].lo + boxes[t].hi) * 0.5;
        bvh.order.push_back(uint32_t(t));
    }
    struct Task {
        uint32_t node, first, count;
    };
    bvh.nodes.push_back({});
    std::vector<Task> stack{{0, 0, uint32_t(bvh.order.size())}};
    while (!stack.empty()) {
        Task task = stack.back();
        stack.pop_back();
        Box box, centerBox;
        for (uint32_t i = task.first; i < task.first + task.count; ++i) {
            box.grow(boxes[bvh.order[i]]);
            centerBox.grow(centers[bvh.order[i]]);
        }
        bvh.nodes[task.node].box = box;
        dvec3 extent = centerBox.hi - centerBox.lo;
        int axis = extent.x > extent.y ? (extent.x > extent.z ? 0 : 2) : (extent.y > extent.z ? 1 : 2);
        if (task.count <= 4 || !(extent[axis] > 0)) {
            bvh.nodes[task.node].first = task.first;
            bvh.nodes[task.node].count = task.count;
            continue;
        }
        uint32_t mid = task.first + task.count / 2;
        std::nth_element(bvh.order.begin() + task.first, bvh.order.begin() + mid,
                         bvh.order.begin() + task.first + task.count,
                         [&](uint32_t a, uint32_t b) { return centers[a][axis] < centers[b][axis]; });
        uint32_t left = uint32_t(bvh.nodes.size());
        bvh.nodes.push_back({});
        bvh.nodes.push_back({});
        bvh.nodes[task.node].left = left;
        bvh.nodes[task.node].right = left + 1;
        stack.push_back({left, task.first, mid - task.first});
        stack.push_back({left + 1, mid, task.first + task.count - mid});
    }
    return bvh;
}

bool hitsBox(const Box& b, const dvec3& origin, const dvec3& invDir, double tMax) {
    double t0 = 0.0, t1 = tMax;
    for (int a = 0; a < 3; ++a) {
        double n = (b.lo[a] - origin[a]) * invDir[a];
        double f = (b.hi[a] - origin[a]) * invDir[a];
        if (std::isnan(n) || std::isnan(f)) { // ray parallel to and on a slab plane
            if (origin[a] < b.lo[a] || origin[a] > b.hi[a]) return false;
            continue;
        }
        if (n > f) std::swap(n, f);
        t0 = std::max(t0, n);
        t1 = std::min(t1, f);
        if (t0 > t1) return false;
    }
    return true;
}

struct Hit {
    double t = INFINITY;
    uint32_t triangle = UINT32_MAX;
    double u = 0, v = 0; // barycentrics of vertices 1 and 2 along the ray (perspective-correct)
};

// ---- the frame's camera, as rays
// -----------------------------------------------------------------------------

struct RayCamera {
    const Camera& cam;
    double aspect, tanHalf;
    uint32_t width, height;

    // Ray through the center of pixel (x, y); its direction has a forward component of exactly 1, so the ray
    // parameter of a hit is its view depth, the quantity the near and far planes clip.
    void ray(uint32_t x, uint32_t y, dvec3& origin, dvec3& dir) const {
        rayAt(x + 0.5, y + 0.5, origin, dir);
    }

    // The ray through any position (px, py) of the frame, in pixels.
    void rayAt(double px, double py, dvec3& origin, dvec3& dir) const {
        double ndcX = (2.0 * px / width) - 1.0;
        double ndcY = 1.0 - (2.0 * py / height);
        dvec3 right = cam.rotation[0], up = cam.rotation[1], forward = -cam.rotation[2];
        if (cam.orthographic) {
            origin = cam.position + right * (ndcX * cam.xmag) + up * (ndcY * cam.ymag);
            dir = forward;
        } else {
            origin = cam.position;
            dir = forward + right * (ndcX * aspect * tanHalf) + up * (ndcY * tanHalf);
        }
    }

    // Homogeneous 2D coordinates (X, Y, W) of a world point, in pixels: its screen position is (X/W, Y/W),
    // and W is its view depth (1 for an orthographic camera). Defined behind the camera too (W <= 0).
    dvec3 homogeneous(const dvec3& p) const {
        dvec3 v = glm::transpose(cam.rotation) * (p - cam.position);
        if (cam.orthographic)
            return {(v.x / cam.xmag + 1.0) * 0.5 * width, (1.0 - v.y / cam.ymag) * 0.5 * height, 1.0};
        double depth = -v.z;
        return {(v.x / (aspect * tanHalf) + depth) * 0.5 * width, (depth - v.y / tanHalf) * 0.5 * height,
                depth};
    }
};

} // namespace

dvec3 shadeReference(const Scene& scene, const Material& m, const ShadePoint& p, Specular specular) {
    ShadeParts parts = shadeReferenceParts(scene, m, p, specular);
    return parts.emission + parts.ambient + parts.lit + parts.specular;
}

ShadeParts shadeReferenceParts(const Scene& scene, const Material& m, const ShadePoint& p,
                               Specular specular) {
    dvec3 kd = m.diffuse * p.vertexColor;
    dvec3 ka = m.ambient * p.vertexColor;
    ShadeParts parts;
    if (m.unlit) {
        parts.lit = kd;
        return parts;
    }
    dvec3 toEye = p.eye - p.position;
    double eyeDistance = glm::length(toEye);
    dvec3 V = eyeDistance > 0 ? toEye / eyeDistance : p.normal;
    const dvec3& N = p.normal;
    parts.emission = m.emissive;
    parts.ambient = scene.ambient * ka;
    for (const Light& light : scene.lights) {
        dvec3 L;
        double attenuation = 1.0, window = 1.0, spot = 1.0;
        if (light.type == LightType::Directional) {
            L = -light.direction;
        } else {
            dvec3 toLight = light.position - p.position;
            double d = glm::length(toLight);
            L = toLight / std::max(d, 1e-6);
            const dvec3& k = light.attenuation;
            attenuation = 1.0 / std::max(k.x + k.y * d + k.z * d * d, 1e-4);
            if (light.range > 0) window = std::clamp(1.0 - std::pow(d / light.range, 4.0), 0.0, 1.0);
            if (light.type == LightType::Spot) {
                double cosOuter = std::cos(light.outerCone), cosInner = std::cos(light.innerCone);
                double s = (glm::dot(-L, light.direction) - cosOuter) / std::max(cosInner - cosOuter, 1e-4);
                s = std::clamp(s, 0.0, 1.0);
                spot = s * s;
            }
        }
        double nDotL = glm::dot(N, L);
        double spec = 0.0;
        if (nDotL >
            1e-5) { // lum: no specular where there is no diffuse, gated above rounding (docs/lighting.md)
            if (specular == Specular::Blinn) {
                dvec3 H = L + V;
                double h = glm::length(H);
                spec = h < 1e-6 ? 0.0 : powz(std::max(glm::dot(N, H / h), 0.0), m.shininess);
            } else {
                dvec3 R = 2.0 * glm::dot(N, L) * N - L; // reflect(-L, N)
                spec = powz(std::max(glm::dot(R, V), 0.0), m.shininess);
            }
        }
        const dvec3 scale = attenuation * window * spot * light.intensity;
        parts.lit += scale * kd * std::max(nDotL, 0.0);
        parts.specular += scale * m.specular * spec;
    }
    return parts;
}

ReferenceFrame renderReference(const Scene& scene, const FrameSettings& settings,
                               const ReferenceOptions& options) {
    const uint32_t W = settings.width, H = settings.height;
    const ShadingVariant& variant = settings.variant;
    ReferenceFrame frame;
    frame.color = Image(W, H);
    frame.ids.assign(size_t(W) * H, kBackgroundId);
    if (!scene.textures.empty()) frame.allowance.assign(size_t(W) * H * 3, 0.0f);
    if (options.hits) frame.hits.assign(size_t(W) * H, glm::dvec2(0.0));

    size_t triangles = scene.triangleCount();
    std::vector<uint32_t> drawOf(triangles, 0);
    for (uint32_t d = 0; d < scene.draws.size(); ++d)
        for (uint32_t c = scene.draws[d].firstIndex;
             c < scene.draws[d].firstIndex + scene.draws[d].indexCount; c += 3)
            drawOf[c / 3] = d;
    std::vector<bool> replaced(triangles,
                               false); // triangles of meshes whose analytic sphere is drawn instead
    if (options.analytic)
        for (const AnalyticSphere& s : scene.spheres)
            for (uint32_t c = 0; c < scene.draws[s.draw].indexCount; c += 3)
                replaced[(scene.draws[s.draw].firstIndex + c) / 3] = true;
    Bvh bvh = buildBvh(scene, replaced);

    RayCamera rc{scene.camera, double(W) / double(H), std::tan(scene.camera.yfov / 2), W, H};
    const Camera& cam = scene.camera;

    auto materialOf = [&](uint32_t t) -> const Material& {
        return scene.materials[scene.draws[drawOf[t]].material];
    };

    // Per-corner lighting for Gouraud shading, front and back, computed once, in its parts: a texel scales
    // the lit part per fragment, as the GPU's two varyings let it (docs/interpolation.md). Per corner, not
    // per vertex: a vertex whose normal vanishes takes each of its triangles' face normals.
    std::vector<ShadeParts> litFront, litBack;
    auto cornerNormal = [&](size_t c) {
        const dvec3& n = scene.normals[scene.indices[c]];
        return glm::length(n) < 1e-6 ? scene.faceNormals[c / 3] : glm::normalize(n);
    };
    if (variant.lighting == Lighting::Vertex) {
        litFront.resize(scene.indices.size());
        litBack.resize(scene.indices.size());
        for (size_t c = 0; c < scene.indices.size(); ++c) {
            const Material& m = materialOf(uint32_t(c / 3));
            const size_t v = scene.indices[c];
            dvec3 n = cornerNormal(c);
            litFront[c] = shadeReferenceParts(scene, m, {scene.positions[v], n, cam.position, scene.color(v)},
                                              variant.specular);
            litBack[c] =
                m.doubleSided
                    ? shadeReferenceParts(scene, m, {scene.positions[v], -n, cam.position, scene.color(v)},
                                          variant.specular)
                    : litFront[c];
        }
    }

    // The interpolation weights of triangle t's vertices at pixel position (px, py), by the variant's
    // qualifier, extended past the triangle's edges (the neighbours a texture's level of detail looks at).
    auto weightsAt = [&](uint32_t t, double px, double py) -> dvec3 {
        switch (variant.interp) {
        case Interp::Flat:
            return {1.0, 0.0, 0.0}; // the provoking vertex
        case Interp::NoPerspective: {
            // Linear in framebuffer space over the whole triangle, whatever part of it the rasterizer clips
            // (docs/interpolation.md): the 2D barycentrics of the pixel position with respect to the three
            // projected vertices. The homogeneous edge function E_i = (h_j x h_k) . p is W_j W_k times vertex
            // i's 2D weight (normalized, E_i gives the perspective-correct weights); W_i E_i is W_0 W_1 W_2
            // times it, with no division by a W, so a vertex behind the camera (W <= 0, projected through the
            // eye) is no special case.
            dvec3 h[3];
            for (int k = 0; k < 3; ++k)
                h[k] = rc.homogeneous(scene.positions[scene.indices[3 * t + size_t(k)]]);
            const dvec3 p(px, py, 1.0);
            dvec3 e(h[0].z * glm::dot(glm::cross(h[1], h[2]), p),
                    h[1].z * glm::dot(glm::cross(h[2], h[0]), p),
                    h[2].z * glm::dot(glm::cross(h[0], h[1]), p));
            double sum = e.x + e.y + e.z;
            if (std::abs(sum) > 0 && std::isfinite(sum)) return e / sum;
            [[fallthrough]]; // seen exactly edge-on: no screen area; the ray's weights
        }
        default: {
            // Perspective-correct: where the ray through (px, py) meets the triangle's plane.
            dvec3 origin, dir;
            rc.rayAt(px, py, origin, dir);
            const dvec3& p0 = scene.positions[scene.indices[3 * t]];
            dvec3 e1 = scene.positions[scene.indices[3 * t + 1]] - p0,
                  e2 = scene.positions[scene.indices[3 * t + 2]] - p0;
            dvec3 pv = glm::cross(dir, e2);
            double det = glm::dot(e1, pv);
            if (det == 0.0) return {1.0, 0.0, 0.0};
            dvec3 tv = origin - p0, qv = glm::cross(tv, e1);
            double u = glm::dot(tv, pv) / det, v = glm::dot(dir, qv) / det;
            return {1.0 - u - v, u, v};
        }
        }
    };
    auto uvAt = [&](uint32_t t, const dvec3& w) {
        return w[0] * scene.texCoords[scene.indices[3 * t]] +
               w[1] * scene.texCoords[scene.indices[3 * t + 1]] +
               w[2] * scene.texCoords[scene.indices[3 * t + 2]];
    };
    // A texture's level of detail as the GPU derives it: texture coordinates differenced across the pixel's
    // 2x2 quad (from its top-left pixel, as coarse derivatives are), scaled to level 0's texels, the longer
    // of the two axes, log2.
    auto lodAt = [&](uint32_t t, uint32_t x, uint32_t y, const SceneTexture& tex) {
        const double x0 = double(x & ~1u) + 0.5, y0 = double(y & ~1u) + 0.5;
        const double px = x + 0.5, py = y + 0.5;
        glm::dvec2 size(tex.image->base->width, tex.image->base->height);
        glm::dvec2 dx = (uvAt(t, weightsAt(t, x0 + 1, py)) - uvAt(t, weightsAt(t, x0, py))) * size,
                   dy = (uvAt(t, weightsAt(t, px, y0 + 1)) - uvAt(t, weightsAt(t, px, y0))) * size;
        double rho = std::max(glm::length(dx), glm::length(dy));
        return rho > 0 ? std::log2(rho) : -INFINITY;
    };

    // The nearest hit after `after` along the ray (ordered by distance, then triangle, so that coplanar
    // triangles come one after the other): a masked texel or a blended surface lets the ray go on.
    auto nearestHit = [&](const dvec3& origin, const dvec3& dir, const Hit& after,
                          std::vector<uint32_t>& stack) {
        dvec3 invDir = 1.0 / dir;
        Hit hit;
        hit.t = std::min(cam.zfar, 1e300);
        stack.assign(1, 0);
        while (!stack.empty() && !bvh.order.empty()) {
            const BvhNode& node = bvh.nodes[stack.back()];
            stack.pop_back();
            if (!hitsBox(node.box, origin, invDir, hit.t)) continue;
            if (node.count == 0) {
                stack.push_back(node.left);
                stack.push_back(node.right);
                continue;
            }
            for (uint32_t i = node.first; i < node.first + node.count; ++i) {
                uint32_t t = bvh.order[i];
                const dvec3& p0 = scene.positions[scene.indices[3 * t]];
                dvec3 e1 = scene.positions[scene.indices[3 * t + 1]] - p0,
                      e2 = scene.positions[scene.indices[3 * t + 2]] - p0;
                dvec3 pv = glm::cross(dir, e2);
                double det = glm::dot(e1, pv);
                if (det == 0.0) continue;
                // Back faces of single-sided materials are culled, as the rasterizer does.
                bool back = glm::dot(scene.faceNormals[t], dir) > 0;
                if (back && !materialOf(t).doubleSided) continue;
                dvec3 tv = origin - p0;
                double u = glm::dot(tv, pv) / det;
                if (u < 0 || u > 1) continue;
                dvec3 qv = glm::cross(tv, e1);
                double v = glm::dot(dir, qv) / det;
                if (v < 0 || u + v > 1) continue;
                double th = glm::dot(e2, qv) / det;
                if (th < cam.znear || th > hit.t || (th == hit.t && t >= hit.triangle)) continue;
                if (after.triangle != UINT32_MAX && (th < after.t || (th == after.t && t <= after.triangle)))
                    continue;
                hit = {th, t, u, v};
            }
        }
        return hit;
    };

    // The normal map's normal, as the shader derives it (docs/scenes.md): T = dP/du from the position's and
    // the coordinates' differences across the pixel's quad (the same for any two pixels of a flat triangle),
    // projected off N, B = N x T, the texel's xy scaled.
    auto mappedNormal = [&](uint32_t t, uint32_t x, uint32_t y, dvec3 N, dvec3 texel, double scale,
                            const glm::dvec4& tangent) {
        if (glm::dot(dvec3(tangent), dvec3(tangent)) > 1e-12) { // the file's TANGENT, interpolated
            dvec3 T = dvec3(tangent) - N * glm::dot(N, dvec3(tangent));
            if (glm::dot(T, T) < 1e-30) return N;
            T = glm::normalize(T);
            dvec3 B = glm::cross(N, T) * (tangent.w < 0 ? -1.0 : 1.0);
            dvec3 mapped = T * (texel.x * scale) + B * (texel.y * scale) + N * texel.z;
            double len = glm::length(mapped);
            return len > 1e-6 ? mapped / len : N;
        }
        const double x0 = double(x & ~1u) + 0.5, y0 = double(y & ~1u) + 0.5, px = x + 0.5, py = y + 0.5;
        auto posAt = [&](const dvec3& w) {
            return w[0] * scene.positions[scene.indices[3 * t]] +
                   w[1] * scene.positions[scene.indices[3 * t + 1]] +
                   w[2] * scene.positions[scene.indices[3 * t + 2]];
        };
        dvec3 a = weightsAt(t, x0, py), b = weightsAt(t, x0 + 1, py), c = weightsAt(t, px, y0),
              d = weightsAt(t, px, y0 + 1);
        dvec3 dpx = posAt(b) - posAt(a), dpy = posAt(d) - posAt(c);
        glm::dvec2 dux = uvAt(t, b) - uvAt(t, a), duy = uvAt(t, d) - uvAt(t, c);
        double det = dux.x * duy.y - duy.x * dux.y;
        if (std::abs(det) < 1e-20) return N;
        dvec3 dPdu = (duy.y * dpx - dux.y * dpy) / det;
        dvec3 T = dPdu - N * glm::dot(N, dPdu);
        if (glm::dot(T, T) < 1e-30) return N;
        T = glm::normalize(T);
        dvec3 B = glm::cross(N, T);
        dvec3 mapped = T * (texel.x * scale) + B * (texel.y * scale) + N * texel.z;
        double len = glm::length(mapped);
        return len > 1e-6 ? mapped / len : N;
    };

    // A texel at the level of detail, and how far it moves when the level is snapped down or up to 1/16.
    auto sampleWithSpread = [&](const SceneTexture& tex, glm::dvec2 uv, double lod, glm::dvec4& spread) {
        glm::dvec4 texel = sampleTexture(tex, uv, lod);
        if (lod > 0 && std::isfinite(lod)) {
            glm::dvec4 lo = sampleTexture(tex, uv, std::floor(lod * 16) / 16),
                       hi = sampleTexture(tex, uv, std::ceil(lod * 16) / 16);
            spread = glm::abs(hi - lo);
        }
        return texel;
    };

    // One surface's color and alpha at a pixel: the weights of the variant, the textures, the lighting; and
    // the color's allowance for the level of detail (ReferenceFrame::allowance).
    auto shadeHit = [&](const Hit& hit, const dvec3& dir, uint32_t x, uint32_t y, double& alpha,
                        dvec3& allowance) {
        const uint32_t t = hit.triangle;
        const Material& m = materialOf(t);
        const bool back = glm::dot(scene.faceNormals[t], dir) > 0;
        const dvec3 w = variant.interp == Interp::Smooth ? dvec3(1.0 - hit.u - hit.v, hit.u, hit.v)
                                                         : weightsAt(t, x + 0.5, y + 0.5);
        glm::dvec4 base(1.0), baseSpread(0.0), emissiveSpread(0.0), occlusionSpread(0.0);
        dvec3 emissiveTexel(1.0);
        double occlusion = 1.0;
        glm::dvec3 normalTexel(0.0, 0.0, 1.0);
        const bool normalMapped = m.normalTexture >= 0 && variant.lighting == Lighting::Fragment && !m.unlit;
        if (!scene.texCoords.empty()) {
            const glm::dvec2 uv = uvAt(t, w);
            if (m.occlusionTexture >= 0 && !m.unlit) {
                const SceneTexture& tex = scene.textures[size_t(m.occlusionTexture)];
                double ao = sampleWithSpread(tex, uv, lodAt(t, x, y, tex), occlusionSpread).r;
                occlusion = 1.0 + m.occlusionStrength * (ao - 1.0);
                occlusionSpread *= m.occlusionStrength;
            }
            if (normalMapped) {
                const SceneTexture& tex = scene.textures[size_t(m.normalTexture)];
                normalTexel = dvec3(sampleTexture(tex, uv, lodAt(t, x, y, tex))) * 2.0 - 1.0;
            }
            if (m.baseColorTexture >= 0) {
                const SceneTexture& tex = scene.textures[size_t(m.baseColorTexture)];
                base = sampleWithSpread(tex, uv, lodAt(t, x, y, tex), baseSpread);
            }
            if (m.emissiveTexture >= 0) {
                const SceneTexture& tex = scene.textures[size_t(m.emissiveTexture)];
                emissiveTexel = dvec3(sampleWithSpread(tex, uv, lodAt(t, x, y, tex), emissiveSpread));
            }
        }
        alpha = m.alpha * base.a;
        auto mix3 = [&](auto get) { // get(corner)
            return w[0] * get(3 * t) + w[1] * get(3 * t + 1) + w[2] * get(3 * t + 2);
        };
        ShadeParts parts;
        if (variant.lighting == Lighting::Vertex) {
            const std::vector<ShadeParts>& lit = back ? litBack : litFront;
            parts.emission = lit[3 * t].emission; // per material: the same at every vertex
            parts.ambient = mix3([&](size_t v) { return lit[v].ambient; });
            parts.lit = mix3([&](size_t v) { return lit[v].lit; });
            parts.specular = mix3([&](size_t v) { return lit[v].specular; });
        } else {
            dvec3 P = mix3([&](size_t c) { return scene.positions[scene.indices[c]]; });
            dvec3 n = mix3([&](size_t c) { return scene.normals[scene.indices[c]]; });
            double len = glm::length(n);
            dvec3 N = len < 1e-6 ? scene.faceNormals[t] : n / len;
            if (back) N = -N; // only double-sided materials get here
            const glm::dvec4 tangent = scene.tangents.empty()
                                           ? glm::dvec4(0.0)
                                           : w[0] * scene.tangents[scene.indices[3 * t]] +
                                                 w[1] * scene.tangents[scene.indices[3 * t + 1]] +
                                                 w[2] * scene.tangents[scene.indices[3 * t + 2]];
            if (normalMapped) N = mappedNormal(t, x, y, N, normalTexel, m.normalScale, tangent);
            parts = shadeReferenceParts(
                scene, m, {P, N, cam.position, mix3([&](size_t c) { return scene.color(scene.indices[c]); })},
                variant.specular);
        }
        const dvec3 shaded = occlusion * parts.ambient + parts.lit;
        allowance = parts.emission * dvec3(emissiveSpread) + dvec3(baseSpread) * glm::abs(shaded) +
                    dvec3(base) * occlusionSpread.r * parts.ambient;
        return parts.emission * emissiveTexel + dvec3(base) * shaded + parts.specular;
    };

    auto traceRow = [&](uint32_t y) {
        std::vector<uint32_t> stack;
        for (uint32_t x = 0; x < W; ++x) {
            dvec3 origin, dir;
            rc.ray(x, y, origin, dir);
            size_t pixel = size_t(y) * W + x;
            Hit first = nearestHit(origin, dir, Hit{}, stack);
            // Analytic spheres: the true surface, nearest against the mesh hits.
            const AnalyticSphere* sphereHit = nullptr;
            double sphereT = first.t;
            if (options.analytic)
                for (const AnalyticSphere& s : scene.spheres) {
                    dvec3 oc = origin - s.center;
                    double a = glm::dot(dir, dir), b = glm::dot(oc, dir),
                           c = glm::dot(oc, oc) - s.radius * s.radius;
                    double disc = b * b - a * c;
                    if (disc < 0) continue;
                    double root = std::sqrt(disc);
                    for (double t : {(-b - root) / a, (-b + root) / a})
                        if (t >= cam.znear && t < sphereT) {
                            sphereT = t;
                            sphereHit = &s;
                            break;
                        }
                }
            if (sphereHit) {
                dvec3 P = origin + sphereT * dir;
                const Material& m = scene.materials[scene.draws[sphereHit->draw].material];
                dvec3 c = shadeReference(scene, m, {P, glm::normalize(P - sphereHit->center), cam.position},
                                         variant.specular);
                for (int k = 0; k < 3; ++k)
                    frame.color.at(x, y)[k] = float(c[k]);
                frame.ids[pixel] = kFirstAnalyticSphereId - uint32_t(sphereHit - scene.spheres.data());
                continue;
            }
            // Surfaces front to back: a masked texel under its cutoff lets the ray through, a blended surface
            // adds alpha times its color and passes on (1 - alpha) of the light behind it, and the first
            // opaque one ends the ray and names the pixel, as the GPU's blended draws leave the id behind
            // them.
            dvec3 color(0.0), allowance(0.0);
            double through = 1.0;
            uint32_t id = kBackgroundId;
            Hit hit = first;
            for (int layer = 0; layer < 256 && hit.triangle != UINT32_MAX; ++layer) {
                const Material& m = materialOf(hit.triangle);
                double alpha = 1.0;
                dvec3 spread(0.0);
                dvec3 c = shadeHit(hit, dir, x, y, alpha, spread);
                if (m.alphaMode == AlphaMode::Mask && alpha < m.alphaCutoff) {
                    hit = nearestHit(origin, dir, hit, stack);
                    continue;
                }
                if (m.alphaMode == AlphaMode::Blend) {
                    color += through * alpha * c;
                    allowance += through * alpha * spread;
                    through *= 1.0 - alpha;
                    hit = nearestHit(origin, dir, hit, stack);
                    continue;
                }
                color += through * c;
                allowance += through * spread;
                through = 0.0;
                id = hit.triangle + 1;
                if (options.hits) frame.hits[pixel] = {hit.u, hit.v};
                break;
            }
            color += through * settings.background;
            for (int k = 0; k < 3; ++k)
                frame.color.at(x, y)[k] = float(color[k]);
            if (!frame.allowance.empty())
                for (int k = 0; k < 3; ++k)
                    frame.allowance[pixel * 3 + size_t(k)] = float(allowance[k]);
            frame.ids[pixel] = id;
        }
    };

    unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    std::atomic<uint32_t> nextRow{0};
    for (unsigned i = 0; i < threads; ++i)
        pool.emplace_back([&] {
            for (uint32_t y; (y = nextRow++) < H;)
                traceRow(y);
        });
    for (auto& th : pool)
        th.join();
    return frame;
}

} // namespace pl
