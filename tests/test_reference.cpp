// The reference's lighting formula against hand-computed values of docs/lighting.md.
#include "reference/reference.h"
#include "core/constants.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace pl;
using glm::dvec3;

Scene oneLight(Light l) {
    Scene s;
    s.ambient = dvec3(0.0);
    s.lights = {l};
    return s;
}

Material plain() {
    Material m;
    m.emissive = dvec3(0);
    m.ambient = dvec3(0);
    m.diffuse = dvec3(1);
    m.specular = dvec3(0);
    m.shininess = 1;
    return m;
}

TEST(ReferenceFormula, EmissivePlusAmbientWithoutLights) {
    Scene s;
    s.ambient = dvec3(0.2, 0.3, 0.4);
    Material m = plain();
    m.emissive = dvec3(0.1, 0.0, 0.05);
    m.ambient = dvec3(0.5, 1.0, 0.25);
    dvec3 c =
        shadeReference(s, m, {dvec3(0), dvec3(0, 1, 0), dvec3(0, 1, 0), dvec3(1, 0.5, 1)}, Specular::Blinn);
    // Ke + Ia * Ka * COLOR_0
    EXPECT_NEAR(c.r, 0.1 + 0.2 * 0.5 * 1.0, 1e-15);
    EXPECT_NEAR(c.g, 0.0 + 0.3 * 1.0 * 0.5, 1e-15);
    EXPECT_NEAR(c.b, 0.05 + 0.4 * 0.25 * 1.0, 1e-15);
}

TEST(ReferenceFormula, PointLightInverseSquareAndLambert) {
    Light l;
    l.type = LightType::Point;
    l.position = dvec3(0, 2, 0);
    l.intensity = dvec3(4, 2, 1);
    Scene s = oneLight(l);
    dvec3 c = shadeReference(s, plain(), {dvec3(0), dvec3(0, 1, 0), dvec3(0, 5, 5)}, Specular::Blinn);
    EXPECT_NEAR(c.r, 4.0 / 4.0, 1e-15); // d = 2, f_att = 1/d^2, N.L = 1
    EXPECT_NEAR(c.g, 2.0 / 4.0, 1e-15);
    // Tilted normal: N.L = cos 60
    dvec3 n(std::sin(kPi / 3), std::cos(kPi / 3), 0);
    EXPECT_NEAR(shadeReference(s, plain(), {dvec3(0), n, dvec3(0, 5, 5)}, Specular::Blinn).r, 0.5, 1e-12);
}

TEST(ReferenceFormula, RangeWindowAndAttenuationCoefficients) {
    Light l;
    l.position = dvec3(0, 2, 0);
    l.attenuation = dvec3(1, 0.5, 0.25);
    l.range = 4;
    Scene s = oneLight(l);
    double d = 2, window = 1 - std::pow(d / 4, 4);
    EXPECT_NEAR(shadeReference(s, plain(), {dvec3(0), dvec3(0, 1, 0), dvec3(0, 5, 0)}, Specular::Blinn).r,
                window / (1 + 0.5 * d + 0.25 * d * d), 1e-15);
    s.lights[0].range = 1.5; // beyond the range: nothing
    EXPECT_EQ(shadeReference(s, plain(), {dvec3(0), dvec3(0, 1, 0), dvec3(0, 5, 0)}, Specular::Blinn).r, 0.0);
}

TEST(ReferenceFormula, SpotWithInnerZeroIsTheLabsQuadraticFalloff) {
    Light l;
    l.type = LightType::Spot;
    l.position = dvec3(0, 1, 0);
    l.direction = dvec3(0, -1, 0);
    l.attenuation = dvec3(1, 0, 0);
    l.outerCone = 30 * kPi / 180;
    Scene s = oneLight(l);
    for (double x : {0.0, 0.2, 0.4, 0.55, 0.6, 1.0}) {
        dvec3 P(x, 0, 0);
        dvec3 L = glm::normalize(l.position - P);
        double cosAngle = glm::dot(-L, l.direction);
        double cutoff = std::cos(l.outerCone);
        double lab = cosAngle > cutoff ? std::pow((cosAngle - cutoff) / (1 - cutoff), 2) : 0.0;
        double expected = lab * L.y; // N = +Y, Kd = 1
        EXPECT_NEAR(shadeReference(s, plain(), {P, dvec3(0, 1, 0), dvec3(0, 5, 0)}, Specular::Blinn).r,
                    expected, 1e-14)
            << "x = " << x;
    }
}

TEST(ReferenceFormula, BlinnAndPhongHighlights) {
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(dvec3(-1, -1, 0)); // L = (1, 1, 0)/sqrt2
    Scene s = oneLight(l);
    Material m = plain();
    m.diffuse = dvec3(0);
    m.specular = dvec3(1);
    m.shininess = 10;
    dvec3 N(0, 1, 0), V = glm::normalize(dvec3(0, 1, 1));
    dvec3 L = glm::normalize(dvec3(1, 1, 0));
    double blinn = std::pow(glm::dot(N, glm::normalize(L + V)), 10);
    dvec3 R = 2 * glm::dot(N, L) * N - L;
    double phong = std::pow(std::max(glm::dot(R, V), 0.0), 10);
    EXPECT_NEAR(shadeReference(s, m, {dvec3(0), N, V * 3.0}, Specular::Blinn).r, blinn, 1e-14);
    EXPECT_NEAR(shadeReference(s, m, {dvec3(0), N, V * 3.0}, Specular::Phong).r, phong, 1e-14);
}

TEST(ReferenceFormula, Guards) {
    Light l;
    l.type = LightType::Directional;
    l.direction = dvec3(0, 1, 0); // from below: N.L = -1
    Scene s = oneLight(l);
    Material m = plain();
    m.specular = dvec3(1);
    m.shininess = 0; // 0^0 would be 1: lum = 0 must still kill the specular
    EXPECT_EQ(shadeReference(s, m, {dvec3(0), dvec3(0, 1, 0), dvec3(0, -1, 0)}, Specular::Blinn), dvec3(0));
    // L = -V: the half vector vanishes, spec = 0 (not NaN).
    s.lights[0].direction = glm::normalize(dvec3(0, -1, 1));
    dvec3 c = shadeReference(s, m, {dvec3(0), dvec3(0, 1, 0), dvec3(0, -1, 1)}, Specular::Blinn);
    EXPECT_TRUE(std::isfinite(c.r));
    // shininess 0 with N.L > 0: powz gives 1.
    s.lights[0].direction = dvec3(0, -1, 0);
    m.diffuse = dvec3(0);
    EXPECT_EQ(shadeReference(s, m, {dvec3(0), dvec3(0, 1, 0), dvec3(1, 1, 0)}, Specular::Blinn).r, 1.0);
    // A point light on the surface: no NaN, no light.
    Light p;
    p.position = dvec3(0);
    Scene s2 = oneLight(p);
    dvec3 on = shadeReference(s2, plain(), {dvec3(0), dvec3(0, 1, 0), dvec3(0, 1, 0)}, Specular::Blinn);
    EXPECT_EQ(on, dvec3(0));
}

} // namespace
