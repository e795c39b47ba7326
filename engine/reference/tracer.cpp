#include "reference/tracer.h"
#include "../../shaders/shared_types.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace pl {

using glm::dvec3;

Tracer::Tracer(const Scene& s, const FrameSettings& frameSettings, const ReferenceOptions& referenceOptions)
    : scene(s), settings(frameSettings), options(referenceOptions),
      aspect(double(frameSettings.width) / double(frameSettings.height)),
      tanHalf(std::tan(s.camera.yfov / 2)) {
    const size_t triangles = scene.triangleCount();
    drawOf.assign(triangles, 0);
    for (uint32_t d = 0; d < scene.draws.size(); ++d)
        for (uint32_t c = scene.draws[d].firstIndex;
             c < scene.draws[d].firstIndex + scene.draws[d].indexCount; c += 3)
            drawOf[c / 3] = d;
    // Triangles of meshes whose analytic sphere is drawn instead.
    std::vector<bool> replaced(triangles, false);
    if (options.analytic)
        for (const AnalyticSphere& sphere : scene.spheres)
            for (uint32_t c = 0; c < scene.draws[sphere.draw].indexCount; c += 3)
                replaced[(scene.draws[sphere.draw].firstIndex + c) / 3] = true;
    bvh = buildBvh(scene, replaced);
    if (settings.variant.lighting == Lighting::Vertex) perCornerLighting();
}

const Material& Tracer::materialOf(uint32_t t) const {
    return scene.materials[scene.draws[drawOf[t]].material];
}

const dvec3& Tracer::corner(uint32_t t, int k) const {
    return scene.positions[scene.indices[3 * size_t(t) + size_t(k)]];
}

// Per-corner lighting for Gouraud shading, front and back, computed once, in its parts: a texel scales the
// lit part per fragment, as the GPU's two varyings let it (docs/interpolation.md). Per corner, not per
// vertex: a vertex whose normal vanishes takes each of its triangles' face normals.
void Tracer::perCornerLighting() {
    const size_t corners = scene.indices.size();
    litFront.resize(corners);
    litBack.resize(corners);
    for (size_t c = 0; c < corners; ++c) {
        const Material& m = materialOf(uint32_t(c / 3));
        const size_t v = scene.indices[c];
        const dvec3& n0 = scene.normals[v];
        const dvec3 n = glm::length(n0) < 1e-6 ? scene.faceNormals[c / 3] : glm::normalize(n0);
        const Specular specular = settings.variant.specular;
        litFront[c] = shadeReferenceParts(
            scene, m, {scene.positions[v], n, scene.camera.position, scene.color(v)}, specular);
        litBack[c] =
            m.doubleSided
                ? shadeReferenceParts(
                      scene, m, {scene.positions[v], -n, scene.camera.position, scene.color(v)}, specular)
                : litFront[c];
    }
}

// The ray through any position (px, py) of the frame, in pixels; its direction has a forward component of
// exactly 1, so the ray parameter of a hit is its view depth, the quantity the near and far planes clip.
void Tracer::ray(double px, double py, dvec3& origin, dvec3& dir) const {
    const Camera& cam = scene.camera;
    double ndcX = (2.0 * px / settings.width) - 1.0;
    double ndcY = 1.0 - (2.0 * py / settings.height);
    dvec3 right = cam.rotation[0], up = cam.rotation[1], forward = -cam.rotation[2];
    if (cam.orthographic) {
        origin = cam.position + right * (ndcX * cam.xmag) + up * (ndcY * cam.ymag);
        dir = forward;
    } else {
        origin = cam.position;
        dir = forward + right * (ndcX * aspect * tanHalf) + up * (ndcY * tanHalf);
    }
}

// Homogeneous 2D coordinates (X, Y, W) of a world point, in pixels: its screen position is (X/W, Y/W), and W
// is its view depth (1 for an orthographic camera). Defined behind the camera too (W <= 0).
dvec3 Tracer::homogeneous(const dvec3& p) const {
    const Camera& cam = scene.camera;
    const double width = settings.width, height = settings.height;
    dvec3 v = glm::transpose(cam.rotation) * (p - cam.position);
    if (cam.orthographic)
        return {(v.x / cam.xmag + 1.0) * 0.5 * width, (1.0 - v.y / cam.ymag) * 0.5 * height, 1.0};
    double depth = -v.z;
    return {(v.x / (aspect * tanHalf) + depth) * 0.5 * width, (depth - v.y / tanHalf) * 0.5 * height, depth};
}

// The interpolation weights of triangle t's vertices at pixel position (px, py), by the variant's qualifier,
// extended past the triangle's edges (the neighbours a texture's level of detail looks at).
dvec3 Tracer::weightsAt(uint32_t t, double px, double py) const {
    switch (settings.variant.interp) {
    case Interp::Flat:
        return {1.0, 0.0, 0.0}; // the provoking vertex
    case Interp::NoPerspective: {
        // Linear in framebuffer space over the whole triangle, whatever part of it the rasterizer clips
        // (docs/interpolation.md): the 2D barycentrics of the pixel position with respect to the three
        // projected vertices. The homogeneous edge function E_i = (h_j x h_k) . p is W_j W_k times vertex i's
        // 2D weight (normalized, E_i gives the perspective-correct weights); W_i E_i is W_0 W_1 W_2 times it,
        // with no division by a W, so a vertex behind the camera (W <= 0, projected through the eye) is no
        // special case.
        dvec3 h[3];
        for (int k = 0; k < 3; ++k)
            h[k] = homogeneous(corner(t, k));
        const dvec3 p(px, py, 1.0);
        dvec3 e(h[0].z * glm::dot(glm::cross(h[1], h[2]), p), h[1].z * glm::dot(glm::cross(h[2], h[0]), p),
                h[2].z * glm::dot(glm::cross(h[0], h[1]), p));
        double sum = e.x + e.y + e.z;
        if (std::abs(sum) > 0 && std::isfinite(sum)) return e / sum;
        [[fallthrough]]; // seen exactly edge-on: no screen area; the ray's weights
    }
    default: {
        // Perspective-correct: where the ray through (px, py) meets the triangle's plane.
        dvec3 origin, dir;
        ray(px, py, origin, dir);
        PlaneHit plane;
        if (!rayTriangle(origin, dir, corner(t, 0), corner(t, 1), corner(t, 2), false, plane))
            return {1.0, 0.0, 0.0};
        return {1.0 - plane.u - plane.v, plane.u, plane.v};
    }
    }
}

glm::dvec2 Tracer::uvAt(uint32_t t, const dvec3& w) const {
    return w[0] * scene.texCoords[scene.indices[3 * t]] + w[1] * scene.texCoords[scene.indices[3 * t + 1]] +
           w[2] * scene.texCoords[scene.indices[3 * t + 2]];
}

// A texture's level of detail as the GPU derives it: texture coordinates differenced across the pixel's 2x2
// quad (from its top-left pixel, as coarse derivatives are), scaled to level 0's texels, the longer of the
// two axes, log2.
double Tracer::lodAt(uint32_t t, uint32_t x, uint32_t y, const SceneTexture& tex) const {
    const double x0 = double(x & ~1u) + 0.5, y0 = double(y & ~1u) + 0.5;
    const double px = x + 0.5, py = y + 0.5;
    glm::dvec2 size(tex.image->base->width, tex.image->base->height);
    glm::dvec2 dx = (uvAt(t, weightsAt(t, x0 + 1, py)) - uvAt(t, weightsAt(t, x0, py))) * size,
               dy = (uvAt(t, weightsAt(t, px, y0 + 1)) - uvAt(t, weightsAt(t, px, y0))) * size;
    double rho = std::max(glm::length(dx), glm::length(dy));
    return rho > 0 ? std::log2(rho) : -INFINITY;
}

// The nearest hit after `after` along the ray (ordered by distance, then triangle, so that coplanar triangles
// come one after the other): a masked texel or a blended surface lets the ray go on.
Tracer::Hit Tracer::nearestHit(const dvec3& origin, const dvec3& dir, const Hit& after,
                               std::vector<uint32_t>& stack) const {
    const Camera& cam = scene.camera;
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
            // Back faces of single-sided materials are culled, as the rasterizer does.
            bool back = glm::dot(scene.faceNormals[t], dir) > 0;
            if (back && !materialOf(t).doubleSided) continue;
            PlaneHit plane;
            if (!rayTriangle(origin, dir, corner(t, 0), corner(t, 1), corner(t, 2), true, plane)) continue;
            const double th = plane.t;
            if (th < cam.znear || th > hit.t || (th == hit.t && t >= hit.triangle)) continue;
            if (after.triangle != UINT32_MAX && (th < after.t || (th == after.t && t <= after.triangle)))
                continue;
            hit = {th, t, plane.u, plane.v};
        }
    }
    return hit;
}

// The normal map's normal, as the shader derives it (docs/scenes.md): T = dP/du from the position's and the
// coordinates' differences across the pixel's quad (the same for any two pixels of a flat triangle),
// projected off N, B = N x T, the texel's xy scaled. Degenerate frames keep N by the shader's relative guards
// (shared_types.h), so that float and double agree on which frames those are.
dvec3 Tracer::mappedNormal(uint32_t t, uint32_t x, uint32_t y, dvec3 N, dvec3 texel, double scale,
                           const glm::dvec4& tangent) const {
    dvec3 T, B;
    if (glm::dot(dvec3(tangent), dvec3(tangent)) > 1e-12) { // the file's TANGENT, interpolated
        T = dvec3(tangent) - N * glm::dot(N, dvec3(tangent));
        if (glm::length(T) <= PL_GUARD_TANGENT_SINE * glm::length(dvec3(tangent))) return N;
        T = glm::normalize(T);
        B = glm::cross(N, T) * (tangent.w < 0 ? -1.0 : 1.0);
    } else {
        const double x0 = double(x & ~1u) + 0.5, y0 = double(y & ~1u) + 0.5, px = x + 0.5, py = y + 0.5;
        auto posAt = [&](const dvec3& w) {
            return w[0] * corner(t, 0) + w[1] * corner(t, 1) + w[2] * corner(t, 2);
        };
        dvec3 a = weightsAt(t, x0, py), b = weightsAt(t, x0 + 1, py), c = weightsAt(t, px, y0),
              d = weightsAt(t, px, y0 + 1);
        dvec3 dpx = posAt(b) - posAt(a), dpy = posAt(d) - posAt(c);
        glm::dvec2 dux = uvAt(t, b) - uvAt(t, a), duy = uvAt(t, d) - uvAt(t, c);
        double det = dux.x * duy.y - duy.x * dux.y;
        if (!(std::abs(det) > PL_GUARD_TANGENT_SINE * glm::length(dux) * glm::length(duy))) return N;
        dvec3 dPdu = (duy.y * dpx - dux.y * dpy) / det;
        T = dPdu - N * glm::dot(N, dPdu);
        if (!(glm::length(T) > PL_GUARD_TANGENT_SINE * glm::length(dPdu))) return N;
        T = glm::normalize(T);
        B = glm::cross(N, T);
    }
    return glm::normalize(T * (texel.x * scale) + B * (texel.y * scale) +
                          N * std::max(std::abs(texel.z), PL_GUARD_MAPPED_NORMAL));
}

namespace {

// A texel at the level of detail, and how far it moves when the level is snapped down or up to 1/16.
glm::dvec4 sampleWithSpread(const SceneTexture& tex, glm::dvec2 uv, double lod, glm::dvec4& spread) {
    glm::dvec4 texel = sampleTexture(tex, uv, lod);
    if (lod > 0 && std::isfinite(lod)) {
        glm::dvec4 lo = sampleTexture(tex, uv, std::floor(lod * 16) / 16),
                   hi = sampleTexture(tex, uv, std::ceil(lod * 16) / 16);
        spread = glm::abs(hi - lo);
    }
    return texel;
}

// A light's terms interpolated across the corners as Gouraud shading interpolates its colors.
LightTerm interpolated(const std::vector<std::vector<LightTerm>>& corners, size_t light, const dvec3& w) {
    LightTerm out = corners[0][light];
    auto mix = [&](auto get) {
        return w[0] * get(corners[0][light]) + w[1] * get(corners[1][light]) + w[2] * get(corners[2][light]);
    };
    out.toLight = mix([](const LightTerm& t) { return t.toLight; });
    out.distance = mix([](const LightTerm& t) { return t.distance; });
    out.nDotL = mix([](const LightTerm& t) { return t.nDotL; });
    out.highlight = mix([](const LightTerm& t) { return t.highlight; });
    out.attenuation = mix([](const LightTerm& t) { return t.attenuation; });
    out.window = mix([](const LightTerm& t) { return t.window; });
    out.spot = mix([](const LightTerm& t) { return t.spot; });
    out.coneCos = mix([](const LightTerm& t) { return t.coneCos; });
    out.lum = mix([](const LightTerm& t) { return t.lum ? 1.0 : 0.0; }) > 0.5;
    out.diffuse = mix([](const LightTerm& t) { return t.diffuse; });
    out.specular = mix([](const LightTerm& t) { return t.specular; });
    return out;
}

} // namespace

Tracer::Texels Tracer::sampleMaterial(const Material& m, uint32_t t, const dvec3& w, uint32_t x,
                                      uint32_t y) const {
    Texels tx;
    tx.normalMapped = m.normalTexture >= 0 && settings.variant.lighting == Lighting::Fragment && !m.unlit;
    tx.ambientMapped = m.ambientTexture >= 0 && !m.unlit && !scene.texCoords.empty();
    if (scene.texCoords.empty()) return tx;
    const glm::dvec2 uv = uvAt(t, w);
    auto map = [&](int index) -> const SceneTexture& { return scene.textures[size_t(index)]; };
    if (m.occlusionTexture >= 0 && !m.unlit) {
        const SceneTexture& tex = map(m.occlusionTexture);
        double ao = sampleWithSpread(tex, uv, lodAt(t, x, y, tex), tx.occlusionSpread).r;
        tx.occlusion = 1.0 + m.occlusionStrength * (ao - 1.0);
        tx.occlusionSpread *= m.occlusionStrength;
    }
    if (tx.normalMapped) {
        const SceneTexture& tex = map(m.normalTexture);
        tx.normal = dvec3(sampleTexture(tex, uv, lodAt(t, x, y, tex))) * 2.0 - 1.0;
    }
    if (m.baseColorTexture >= 0) {
        const SceneTexture& tex = map(m.baseColorTexture);
        tx.base = sampleWithSpread(tex, uv, lodAt(t, x, y, tex), tx.baseSpread);
    }
    if (m.emissiveTexture >= 0) {
        const SceneTexture& tex = map(m.emissiveTexture);
        tx.emissive = dvec3(sampleWithSpread(tex, uv, lodAt(t, x, y, tex), tx.emissiveSpread));
    }
    if (m.specularTexture >= 0 && !m.unlit) {
        const SceneTexture& tex = map(m.specularTexture);
        tx.specular = dvec3(sampleWithSpread(tex, uv, lodAt(t, x, y, tex), tx.specularSpread));
    }
    if (tx.ambientMapped) {
        const SceneTexture& tex = map(m.ambientTexture);
        tx.ambient = dvec3(sampleWithSpread(tex, uv, lodAt(t, x, y, tex), tx.ambientSpread));
    }
    return tx;
}

// One surface's color and alpha at a pixel: the weights of the variant, the textures, the lighting; and the
// color's allowance for the level of detail (ReferenceFrame::allowance).
Tracer::Layer Tracer::shadeHit(const Hit& hit, const dvec3& dir, uint32_t x, uint32_t y,
                               SurfaceExplanation* explanation) const {
    const ShadingVariant& variant = settings.variant;
    const uint32_t t = hit.triangle;
    const Material& m = materialOf(t);
    const bool back = glm::dot(scene.faceNormals[t], dir) > 0;
    const dvec3 smooth(1.0 - hit.u - hit.v, hit.u, hit.v);
    const dvec3 w = variant.interp == Interp::Smooth ? smooth : weightsAt(t, x + 0.5, y + 0.5);
    const Texels tx = sampleMaterial(m, t, w, x, y);
    auto mix3 = [&](const dvec3& weights, auto get) { // get(corner)
        return weights[0] * get(3 * t) + weights[1] * get(3 * t + 1) + weights[2] * get(3 * t + 2);
    };
    auto position = [&](size_t c) { return scene.positions[scene.indices[c]]; };
    auto normalOf = [&](size_t c) { return scene.normals[scene.indices[c]]; };
    auto colorOf = [&](size_t c) { return scene.color(scene.indices[c]); };
    ShadeParts parts;
    std::vector<LightTerm> terms;
    std::vector<LightTerm>* keep = explanation ? &terms : nullptr;
    const dvec3 P = mix3(w, position), n = mix3(w, normalOf);
    dvec3 N = glm::length(n) < 1e-6 ? scene.faceNormals[t] : n / glm::length(n);
    if (back) N = -N; // only double-sided materials get here
    if (variant.lighting == Lighting::Vertex) {
        const std::vector<ShadeParts>& lit = back ? litBack : litFront;
        parts.emission = lit[3 * t].emission; // per material: the same at every vertex
        parts.ambient = mix3(w, [&](size_t v) { return lit[v].ambient; });
        parts.lit = mix3(w, [&](size_t v) { return lit[v].lit; });
        parts.specular = mix3(w, [&](size_t v) { return lit[v].specular; });
    } else {
        const glm::dvec4 tangent = scene.tangents.empty()
                                       ? glm::dvec4(0.0)
                                       : w[0] * scene.tangents[scene.indices[3 * t]] +
                                             w[1] * scene.tangents[scene.indices[3 * t + 1]] +
                                             w[2] * scene.tangents[scene.indices[3 * t + 2]];
        if (tx.normalMapped) N = mappedNormal(t, x, y, N, tx.normal, m.normalScale, tangent);
        parts = shadeReferenceParts(scene, m, {P, N, scene.camera.position, mix3(w, colorOf)},
                                    variant.specular, keep);
    }
    Layer layer;
    layer.alpha = m.alpha * tx.base.a;
    layer.allowance = parts.emission * dvec3(tx.emissiveSpread) + dvec3(tx.specularSpread) * parts.specular;
    if (tx.ambientMapped) { // the ambient term has its own texel in the base color's place (docs/scenes.md)
        layer.allowance += dvec3(tx.ambientSpread) * glm::abs(tx.occlusion * parts.ambient) +
                           tx.ambient * tx.occlusionSpread.r * parts.ambient +
                           dvec3(tx.baseSpread) * glm::abs(parts.lit);
        layer.color = parts.emission * tx.emissive + tx.ambient * (tx.occlusion * parts.ambient) +
                      dvec3(tx.base) * parts.lit + tx.specular * parts.specular;
    } else {
        const dvec3 shaded = tx.occlusion * parts.ambient + parts.lit;
        layer.allowance +=
            dvec3(tx.baseSpread) * glm::abs(shaded) + dvec3(tx.base) * tx.occlusionSpread.r * parts.ambient;
        layer.color = parts.emission * tx.emissive + dvec3(tx.base) * shaded + tx.specular * parts.specular;
    }
    if (!explanation) return layer;

    SurfaceExplanation& e = *explanation;
    e.triangle = t;
    e.draw = drawOf[t];
    e.material = scene.draws[e.draw].material;
    e.materialName = m.name;
    e.backFace = back;
    e.alpha = layer.alpha;
    e.weights = w;
    e.smoothWeights = smooth;
    e.position = P;
    e.smoothPosition = mix3(smooth, position);
    e.interpolatedNormal = n;
    e.smoothNormal = mix3(smooth, normalOf);
    e.normal = N;
    const dvec3 toEye = scene.camera.position - P;
    e.view = glm::length(toEye) > 0 ? toEye / glm::length(toEye) : N;
    if (m.unlit) {
        e.unlit = dvec3(tx.base) * parts.lit;
        return layer;
    }
    e.emissive = parts.emission * tx.emissive;
    e.ambient = (tx.ambientMapped ? tx.ambient : dvec3(tx.base)) * tx.occlusion * parts.ambient;
    if (variant.lighting == Lighting::Vertex) {
        // The corners' terms, as perCornerLighting shaded them.
        e.perVertex = true;
        for (int k = 0; k < 3; ++k) {
            const size_t c = 3 * size_t(t) + size_t(k), v = scene.indices[c];
            const dvec3& n0 = scene.normals[v];
            dvec3 cn = glm::length(n0) < 1e-6 ? scene.faceNormals[t] : glm::normalize(n0);
            if (back && m.doubleSided) cn = -cn;
            std::vector<LightTerm> cornerTerms;
            shadeReferenceParts(scene, m, {scene.positions[v], cn, scene.camera.position, scene.color(v)},
                                variant.specular, &cornerTerms);
            e.cornerLights.push_back(std::move(cornerTerms));
        }
        for (size_t i = 0; i < scene.lights.size(); ++i)
            terms.push_back(interpolated(e.cornerLights, i, w));
    }
    for (LightTerm& term : terms) {
        term.diffuse *= dvec3(tx.base); // a base color texel multiplies the lit part
        term.specular *= tx.specular;   // a specular texel, Ks
    }
    e.lights = std::move(terms);
    return layer;
}

// The nearest analytic sphere along the ray before t, which it then sets.
const AnalyticSphere* Tracer::nearestSphere(const dvec3& origin, const dvec3& dir, double& tNearest) const {
    const AnalyticSphere* nearest = nullptr;
    for (const AnalyticSphere& s : scene.spheres) {
        dvec3 oc = origin - s.center;
        double a = glm::dot(dir, dir), b = glm::dot(oc, dir), c = glm::dot(oc, oc) - s.radius * s.radius;
        double disc = b * b - a * c;
        if (disc < 0) continue;
        double root = std::sqrt(disc);
        for (double t : {(-b - root) / a, (-b + root) / a})
            if (t >= scene.camera.znear && t < tNearest) {
                tNearest = t;
                nearest = &s;
                break;
            }
    }
    return nearest;
}

Tracer::Pixel Tracer::trace(uint32_t x, uint32_t y, std::vector<uint32_t>& stack,
                            PixelExplanation* explanation) const {
    Pixel pixel;
    pixel.id = kBackgroundId;
    if (explanation) *explanation = PixelExplanation{x, y};
    dvec3 origin, dir;
    ray(x + 0.5, y + 0.5, origin, dir);
    Hit first = nearestHit(origin, dir, Hit{}, stack);
    // Analytic spheres: the true surface, nearest against the mesh hits.
    double sphereT = first.t;
    if (const AnalyticSphere* sphere = options.analytic ? nearestSphere(origin, dir, sphereT) : nullptr) {
        dvec3 P = origin + sphereT * dir;
        const Material& m = scene.materials[scene.draws[sphere->draw].material];
        const ShadePoint point{P, glm::normalize(P - sphere->center), scene.camera.position};
        pixel.id = kFirstAnalyticSphereId - uint32_t(sphere - scene.spheres.data());
        if (explanation) {
            SurfaceExplanation e;
            e.analyticSphere = true;
            e.draw = sphere->draw;
            e.material = scene.draws[sphere->draw].material;
            e.materialName = m.name;
            e.position = e.smoothPosition = P;
            e.normal = e.interpolatedNormal = e.smoothNormal = point.normal;
            e.view = glm::normalize(scene.camera.position - P);
            ShadeParts parts = shadeReferenceParts(scene, m, point, settings.variant.specular, &e.lights);
            e.emissive = parts.emission;
            e.ambient = parts.ambient;
            if (m.unlit) e.unlit = parts.lit;
            explanation->surfaces.push_back(std::move(e));
        }
        pixel.color = shadeReference(scene, m, point, settings.variant.specular);
        if (explanation) {
            explanation->color = dvec3(glm::vec3(pixel.color)); // as the frame stores it: float
            explanation->id = pixel.id;
        }
        pixel.color = dvec3(glm::vec3(pixel.color));
        return pixel;
    }
    // Surfaces front to back: a masked texel under its cutoff lets the ray through, a blended surface adds
    // alpha times its color and passes on (1 - alpha) of the light behind it, and the first opaque one ends
    // the ray and names the pixel, as the GPU's blended draws leave the id behind them.
    double through = 1.0;
    Hit hit = first;
    for (int layerIndex = 0; layerIndex < 256 && hit.triangle != UINT32_MAX; ++layerIndex) {
        const Material& m = materialOf(hit.triangle);
        std::optional<SurfaceExplanation> e; // only when explaining: the tracer's every pixel does without
        if (explanation) e.emplace();
        Layer layer = shadeHit(hit, dir, x, y, e ? &*e : nullptr);
        if (m.alphaMode == AlphaMode::Mask && layer.alpha < m.alphaCutoff) {
            hit = nearestHit(origin, dir, hit, stack);
            continue;
        }
        const bool blend = m.alphaMode == AlphaMode::Blend;
        const double weight = blend ? through * layer.alpha : through;
        pixel.color += weight * layer.color;
        pixel.allowance += weight * layer.allowance;
        if (explanation) {
            e->weight = weight;
            explanation->surfaces.push_back(std::move(*e));
        }
        if (blend) {
            through *= 1.0 - layer.alpha;
            hit = nearestHit(origin, dir, hit, stack);
            continue;
        }
        through = 0.0;
        pixel.id = hit.triangle + 1;
        pixel.hit = {hit.u, hit.v};
        break;
    }
    pixel.color += through * settings.background;
    if (explanation) {
        explanation->background = through * settings.background;
        explanation->color = dvec3(glm::vec3(pixel.color));
        explanation->id = pixel.id;
    }
    return pixel;
}

} // namespace pl
