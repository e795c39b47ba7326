// Search instead of listing (docs/hard-cases.md, "The search"): seeded random scenes near the numerical
// hazards, each rendered in all 12 variants and compared with the reference under the criterion of
// scenes/hard/: the usual tolerance, plus, on top of it, what the exact image changes when the lights move by
// the float spacing of the scene's camera-relative coordinates (backward stability). CI runs a few seeds;
// tools/scripts/dev/search.sh runs many and lists the failing ones, so that each can be reduced into
// scenes/hard/.
#include "gpu_fixture.h"
#include "core/constants.h"
#include "helpers.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

namespace {

using namespace pl;
using glm::dvec3;

struct Rng {
    std::mt19937_64 engine;
    double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(engine); }
    double logUniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
    bool chance(double p) { return uniform(0, 1) < p; }
    template <class T> T pick(std::initializer_list<T> values) {
        size_t i = std::uniform_int_distribution<size_t>(0, values.size() - 1)(engine);
        return *(values.begin() + i);
    }
    dvec3 direction() {
        dvec3 d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
        return glm::length(d) > 1e-3 ? glm::normalize(d) : dvec3(0, 1, 0);
    }
};

// One triangle in world space, wound counter-clockwise seen from the side its normal points to.
void addTriangle(Scene& s, dvec3 a, dvec3 b, dvec3 c, const glm::dmat4& world, bool smoothNormals) {
    glm::dmat3 m3(world), normalMatrix = glm::inverseTranspose(m3);
    if (glm::determinant(m3) < 0) std::swap(b, c); // a mirroring transform flips the winding, as glTF says
    dvec3 p[3] = {dvec3(world * glm::dvec4(a, 1)), dvec3(world * glm::dvec4(b, 1)),
                  dvec3(world * glm::dvec4(c, 1))};
    dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
    double len = glm::length(face);
    if (!(len > 0) || !std::isfinite(len)) return; // degenerate ones are hard/degenerate_geometry's
    face /= len;
    s.faceNormals.push_back(face);
    dvec3 local[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
        s.indices.push_back(uint32_t(s.positions.size()));
        s.positions.push_back(p[k]);
        // Smooth normals bent away from the face, as a curved mesh's are, through the inverse transpose.
        dvec3 n = smoothNormals
                      ? glm::normalize(normalMatrix * glm::normalize(dvec3(0, 1, 0) + 0.3 * local[k]))
                      : face;
        s.normals.push_back(n);
        s.colors.push_back(dvec3(1.0));
    }
}

Scene randomScene(uint64_t seed) {
    Rng r{std::mt19937_64(seed)};
    Scene s;
    s.path = "search seed " + std::to_string(seed);
    const double scale = r.pick({1.0, 1.0, r.logUniform(1e-4, 1e6)});
    const dvec3 offset =
        r.chance(0.3) ? dvec3(r.uniform(-1e6, 1e6), r.uniform(-1e6, 1e6), r.uniform(-1e6, 1e6)) : dvec3(0);
    // A tilted, maybe mirrored and non-uniformly scaled floor of 4 x 4 quads around the origin.
    glm::dmat4 world = glm::translate(glm::dmat4(1.0), offset);
    world = glm::rotate(world, r.chance(0.5) ? 0.0 : r.uniform(0, kPi), r.direction());
    dvec3 stretch(r.pick({1.0, r.uniform(0.2, 5.0)}), 1.0, r.pick({1.0, r.uniform(0.2, 5.0)}));
    if (r.chance(0.2)) stretch.x = -stretch.x;
    world = glm::scale(world, stretch * scale);
    for (int m = 0; m < 2; ++m) {
        Material mat;
        mat.name = "random " + std::to_string(m);
        mat.diffuse = dvec3(r.uniform(0, 1), r.uniform(0, 1), r.uniform(0, 1));
        mat.ambient = mat.diffuse;
        mat.specular = dvec3(r.uniform(0, 1));
        mat.shininess = r.pick({0.0, 1.0, r.logUniform(1e-3, 1e4), 1e4});
        mat.emissive = r.chance(0.2) ? dvec3(r.uniform(0, 0.2)) : dvec3(0);
        mat.doubleSided = r.chance(0.3);
        s.materials.push_back(mat);
    }
    bool smooth = r.chance(0.5);
    Draw floor{0, 0, 0};
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
            dvec3 a(-1 + 0.5 * i, 0, -1 + 0.5 * j), b = a + dvec3(0, 0, 0.5), c = a + dvec3(0.5, 0, 0),
                                                    d = a + dvec3(0.5, 0, 0.5);
            addTriangle(s, a, b, c, world, smooth);
            addTriangle(s, c, b, d, world, smooth);
        }
    floor.indexCount = uint32_t(s.indices.size());
    s.draws.push_back(floor);
    // Slivers and sub-pixel triangles standing on the floor.
    Draw extras{1, uint32_t(s.indices.size()), 0};
    for (int t = 0; t < 3; ++t) {
        dvec3 base(r.uniform(-1, 1), r.uniform(0, 0.5), r.uniform(-1, 1));
        double size = r.pick({1e-3, r.uniform(0.05, 0.5)});
        double thin = r.pick({1.0, 1e-3});
        addTriangle(s, base, base + dvec3(size, thin * size, 0), base + dvec3(0, size, thin * size), world,
                    false);
    }
    extras.indexCount = uint32_t(s.indices.size()) - extras.firstIndex;
    if (extras.indexCount) s.draws.push_back(extras);

    // Lights near, on and in the floor, from a few to many.
    int count = r.pick({1, 2, 3, 40});
    for (int i = 0; i < count; ++i) {
        Light l;
        l.name = "random " + std::to_string(i);
        l.type = r.pick({LightType::Point, LightType::Spot, LightType::Directional});
        const size_t tri = std::uniform_int_distribution<size_t>(0, s.faceNormals.size() - 1)(r.engine);
        dvec3 onSurface = (s.positions[s.indices[3 * tri]] + s.positions[s.indices[3 * tri + 1]] +
                           s.positions[s.indices[3 * tri + 2]]) /
                          3.0;
        double height = r.pick({0.0, 1e-6, 1e-3, 0.1, 1.0}) * scale;
        l.position =
            onSurface + s.faceNormals[tri] * height + (r.chance(0.3) ? r.direction() * scale : dvec3(0));
        l.direction = r.chance(0.3)   ? -s.faceNormals[tri]
                      : r.chance(0.5) ? glm::normalize(glm::cross(s.faceNormals[tri], r.direction()))
                                      : r.direction();
        if (!(glm::length(l.direction) > 0.5)) l.direction = dvec3(0, -1, 0);
        l.direction = glm::normalize(l.direction);
        l.intensity = dvec3(r.logUniform(1e-3, 1e3) / count);
        l.attenuation = r.pick({dvec3(0, 0, 1), dvec3(1, 0, 0), dvec3(1, 0, 1),
                                dvec3(r.uniform(0, 1), r.uniform(0, 1), r.uniform(0.01, 1))});
        l.attenuation.z /= scale * scale; // keep f_att in the scene's units
        l.attenuation.y /= scale;
        l.outerCone = r.pick({0.5, r.uniform(1, 89), 89.9, 90.0}) * kPi / 180;
        l.innerCone = r.pick({0.0, l.outerCone, r.uniform(0, 1) * l.outerCone});
        if (r.chance(0.2)) l.range = r.uniform(0.2, 3) * scale;
        s.lights.push_back(l);
    }
    s.ambient = dvec3(r.uniform(0, 0.3));

    // A camera from a grazing angle or from above, framing the floor.
    const dvec3 center = dvec3(world * glm::dvec4(0, 0, 0, 1));
    const dvec3 up = glm::normalize(glm::dmat3(world) * dvec3(0, 1, 0) * (stretch.x < 0 ? -1.0 : 1.0));
    double elevation = r.pick({r.uniform(0.1, 1.0), r.uniform(10, 80)}) * kPi / 180;
    dvec3 side = glm::normalize(glm::cross(up, r.direction()));
    if (!std::isfinite(side.x)) side = dvec3(1, 0, 0);
    double extent = 2.5 * scale * std::max({std::abs(stretch.x), std::abs(stretch.z), 1.0});
    dvec3 eye = center + extent * (std::cos(elevation) * side + std::sin(elevation) * up);
    dvec3 back = glm::normalize(eye - center);
    dvec3 right = glm::normalize(glm::cross(dvec3(0, 1, 0), back));
    if (!std::isfinite(right.x) || glm::length(glm::cross(dvec3(0, 1, 0), back)) < 1e-3)
        right = dvec3(1, 0, 0);
    right = glm::normalize(right - back * glm::dot(right, back));
    s.camera.rotation = glm::dmat3(right, glm::cross(back, right), back);
    s.camera.position = eye;
    s.camera.yfov = 50 * kPi / 180;
    s.camera.znear = extent * 0.01;
    s.camera.zfar = extent * 100;
    s.hasCamera = true;
    return s;
}

// What the exact image changes when every light moves by the float spacing of camera-relative coordinates.
std::vector<double> spread(const Scene& scene, const FrameSettings& settings, const ReferenceFrame& ref) {
    double reach = 0;
    for (const dvec3& p : scene.positions)
        reach = std::max(reach, glm::length(p - scene.camera.position));
    // About 8 float ulps at that magnitude, as scenes/hard/'s 1e-6 at unit size.
    return test::lightMoveSpread(scene, settings, ref, reach * 1e-6);
}

// The seeds to run: PHONGLAB_SEARCH_SEEDS=FIRST:COUNT, default 1:6 (a few seconds in CI).
std::pair<uint64_t, uint64_t> seedRange() {
    uint64_t first = 1, count = 6;
    if (const char* e = std::getenv("PHONGLAB_SEARCH_SEEDS")) std::sscanf(e, "%lu:%lu", &first, &count);
    return {first, count};
}

using Search = test::Gpu;

TEST_F(Search, RandomScenesNearTheHazardsMatchTheReference) {
    auto [first, count] = seedRange();
    size_t failures = 0;
    for (uint64_t seed = first; seed < first + count; ++seed) {
        Scene scene = randomScene(seed);
        for (Interp interp : {Interp::Smooth, Interp::Flat, Interp::NoPerspective})
            for (Lighting lighting : {Lighting::Fragment, Lighting::Vertex})
                for (Specular specular : {Specular::Blinn, Specular::Phong}) {
                    FrameSettings settings;
                    settings.width = 64;
                    settings.height = 48;
                    settings.variant = {interp, lighting, specular};
                    GpuFrame gpu = renderWith(scene, settings, {});
                    ReferenceFrame ref = renderReference(scene, settings);
                    std::vector<double> allowance = spread(scene, settings, ref);
                    test::Agreement a = test::agreement(gpu, ref);
                    size_t over = 0, nonFinite = countNonFinite(gpu.color);
                    double worst = 0;
                    for (size_t i = 0; i < a.mask.size(); ++i) {
                        if (!a.mask[i]) continue;
                        for (int k = 0; k < 3; ++k) {
                            size_t c = i * 3 + size_t(k);
                            double r = ref.color.rgb[c], g = gpu.color.rgb[c];
                            double e = std::abs(g - r) /
                                       (test::kGpuTolerance * std::max(1.0, std::abs(r)) + allowance[c]);
                            worst = std::max(worst, std::isfinite(e) ? e : INFINITY);
                            over += e > 1.0;
                        }
                    }
                    double coverage = double(a.sameCoverage) / double(a.total);
                    if (over || nonFinite || coverage < 0.9) {
                        ++failures;
                        ADD_FAILURE() << "seed " << seed << " " << name(interp) << " " << name(lighting)
                                      << " " << name(specular) << ": " << over << " channels over (worst "
                                      << worst << "x), " << nonFinite << " non-finite, coverage " << coverage;
                    }
                }
    }
    std::printf("search: seeds %lu..%lu, %lu scenes x 12 variants, %zu failing\n", (unsigned long)first,
                (unsigned long)(first + count - 1), (unsigned long)count, failures);
}

} // namespace
