#include "bad_scenes.h"
#include "error.h"
#include "helpers.h"
#include "scene.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

namespace {

using namespace pl;
constexpr double kPi = 3.14159265358979323846;

std::string errorOf(const std::string& path) {
    try {
        loadScene(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(Scene, Lab08IsTheLabScene) {
    Scene s = loadScene(test::sourcePath("scenes/lab08.gltf"));
    ASSERT_EQ(s.lights.size(), 1u);
    const Light& l = s.lights[0];
    EXPECT_EQ(l.type, LightType::Point); // the lab starts with its point light
    EXPECT_NEAR(glm::distance(l.position, glm::dvec3(0, 1, 1)), 0, 1e-12);
    EXPECT_NEAR(glm::distance(l.direction, glm::dvec3(0, -1, 0)), 0, 1e-12);
    EXPECT_EQ(l.attenuation, glm::dvec3(1, 0, 1)); // 1 / (1 + d^2): the sphere's front at 0.8, not 4
    // F gives it the lab's spot, which the file carries: down, a 30 degree cut-off; and F again takes it
    // back.
    Light spot = l;
    toggleSpot(spot);
    EXPECT_EQ(spot.type, LightType::Spot);
    EXPECT_NEAR(spot.outerCone, 30 * kPi / 180, 1e-12);
    EXPECT_EQ(spot.innerCone, 0.0);
    toggleSpot(spot);
    EXPECT_EQ(spot.type, LightType::Point);
    EXPECT_EQ(s.ambient, glm::dvec3(0.25));
    EXPECT_TRUE(s.hasCamera); // the lab's camera, written into the file
    EXPECT_NEAR(glm::distance(s.camera.position, glm::dvec3(0, 1.6, 2.5)), 0, 1e-12);
    EXPECT_NEAR(s.camera.yfov, kPi / 3, 1e-12);
    // The camera looks down -Z pitched 15 degrees down.
    glm::dvec3 forward = -s.camera.rotation[2];
    EXPECT_NEAR(forward.y, -std::sin(15 * kPi / 180), 1e-12);
    EXPECT_EQ(s.draws.size(), 4u);
    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_EQ(s.spheres[0].center, glm::dvec3(0, 1, 0));
    EXPECT_EQ(s.spheres[0].radius, 0.5);
    for (const Material& m : s.materials)
        if (m.name == "lab gray") {
            EXPECT_EQ(m.diffuse, glm::dvec3(0.5));
            EXPECT_EQ(m.specular, glm::dvec3(0.5));
            EXPECT_EQ(m.shininess, 30.0);
        }
    // Sphere vertices lie on the sphere of radius 0.5 around (0, 1, 0), normals point outward.
    const Draw& sphere = s.draws[0];
    for (uint32_t c = sphere.firstIndex; c < sphere.firstIndex + sphere.indexCount; c += 97) {
        const uint32_t v = s.indices[c];
        EXPECT_NEAR(glm::distance(s.positions[v], glm::dvec3(0, 1, 0)), 0.5, 1e-6);
        EXPECT_NEAR(glm::dot(s.normals[v], glm::normalize(s.positions[v] - glm::dvec3(0, 1, 0))), 1.0, 1e-6);
    }
}

TEST(Scene, EveryCommittedSceneLoads) {
    for (const char* name : test::kScenes) {
        Scene s = loadScene(test::sourcePath(std::string("scenes/") + name + ".gltf"));
        EXPECT_GT(s.triangleCount(), 0u) << name;
        EXPECT_TRUE(s.warnings.empty()) << name << ": " << s.warnings[0];
    }
    Scene multi = loadScene(test::sourcePath("scenes/multilight.gltf"));
    EXPECT_GE(multi.lights.size(), 8u);
    Scene tri = loadScene(test::sourcePath("scenes/triangle.gltf"));
    ASSERT_EQ(tri.triangleCount(), 1u);
    EXPECT_TRUE(tri.materials[tri.draws[0].material].unlit);
    EXPECT_EQ(tri.colors[0], glm::dvec3(1, 0, 0));
    EXPECT_EQ(tri.colors[1], glm::dvec3(0, 1, 0));
    EXPECT_EQ(tri.colors[2], glm::dvec3(0, 0, 1));
}

TEST(Scene, NormalsUseTheInverseTransposeUnderNonUniformAndMirroringScale) {
    auto dir = test::tempDir("scene-scale");
    for (glm::dvec3 scale : {glm::dvec3(1, 0.1, 5), glm::dvec3(-1, 1, 1), glm::dvec3(2, -3, 0.5)}) {
        nlohmann::json d = test::validGltf();
        // A triangle in the plane x + y + z = 1 with its exact normal as the vertex normal.
        d["buffers"][0]["uri"] =
            test::bufferUri({1, 0, 0, 0, 1, 0, 0, 0, 1, 0.57735027f, 0.57735027f, 0.57735027f, 0.57735027f,
                             0.57735027f, 0.57735027f, 0.57735027f, 0.57735027f, 0.57735027f});
        d["buffers"][0]["byteLength"] = 72;
        d["bufferViews"][0]["byteLength"] = 72;
        d["accessors"].push_back(
            {{"bufferView", 0}, {"byteOffset", 36}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}});
        d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1;
        d["nodes"][0]["scale"] = {scale.x, scale.y, scale.z};
        test::writeFile(dir / "scaled.gltf", d.dump());
        Scene s = loadScene((dir / "scaled.gltf").string());
        ASSERT_EQ(s.triangleCount(), 1u);
        // The true normal of the transformed plane: the face normal from the (possibly swapped) winding.
        glm::dvec3 face = s.faceNormals[0];
        glm::dvec3 expected = glm::normalize(glm::dvec3(1 / scale.x, 1 / scale.y, 1 / scale.z));
        for (int v = 0; v < 3; ++v) {
            EXPECT_NEAR(glm::length(s.normals[size_t(v)]), 1.0, 1e-12);
            EXPECT_NEAR(glm::dot(s.normals[size_t(v)], expected), 1.0, 1e-6)
                << scale.x << "," << scale.y << "," << scale.z;
        }
        // Mirroring flips the winding, so the front face still faces along the normal.
        EXPECT_NEAR(glm::dot(face, expected), 1.0, 1e-6);
        EXPECT_EQ(s.positions[s.indices[0]], scale * glm::dvec3(1, 0, 0)); // the provoking vertex stays first
    }
}

// The bench's and the grader's tessellated spheres keep every other draw's texture coordinates, one per
// vertex.
TEST(Scene, TessellatedSpheresKeepTheOtherDrawsTextureCoordinates) {
    Scene s;
    s.materials.resize(1);
    s.positions = {glm::dvec3(0), glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(1, 1, 0)};
    s.normals.assign(4, glm::dvec3(0, 0, 1));
    s.texCoords = {glm::dvec2(0, 0), glm::dvec2(1, 0), glm::dvec2(0, 1), glm::dvec2(1, 1)};
    s.indices = {0, 1, 2, 2, 1, 3, 0, 1, 2}; // a shared quad, then a stand-in for the sphere's mesh
    s.faceNormals.assign(3, glm::dvec3(0, 0, 1));
    s.draws = {Draw{0, 0, 6}, Draw{0, 6, 3}};
    s.spheres = {AnalyticSphere{glm::dvec3(0, 0, -3), 0.5, 1}};
    Scene out = withTessellatedSpheres(s, 8);
    ASSERT_EQ(out.texCoords.size(), out.positions.size());
    ASSERT_GT(out.draws.at(1).indexCount, 3u);
    for (uint32_t c = 0; c < 6; ++c)
        EXPECT_EQ(out.texCoords[out.indices[c]], s.texCoords[s.indices[c]]) << "corner " << c;
}

TEST(Scene, MissingNormalsBecomeFlatFaceNormals) {
    Scene s = loadScene(test::sourcePath("scenes/triangle.gltf"));
    for (int v = 0; v < 3; ++v)
        EXPECT_EQ(s.normals[size_t(v)], glm::dvec3(0, 0, 1));
}

TEST(Scene, CameraNodeAndCameraIndex) {
    auto dir = test::tempDir("scene-camera");
    nlohmann::json d = test::validGltf();
    d["cameras"].push_back({{"type", "orthographic"},
                            {"orthographic", {{"xmag", 2}, {"ymag", 1}, {"znear", 0.5}, {"zfar", 10}}}});
    d["nodes"].push_back({{"translation", {0, 0, 5}}, {"camera", 1}});
    d["scenes"][0]["nodes"].push_back(3);
    test::writeFile(dir / "cams.gltf", d.dump());
    Scene first = loadScene((dir / "cams.gltf").string());
    EXPECT_TRUE(first.hasCamera);
    EXPECT_FALSE(first.camera.orthographic);
    EXPECT_EQ(first.camera.position, glm::dvec3(0, 0, 3));
    EXPECT_EQ(first.camera.zfar, 100.0);
    LoadOptions o;
    o.cameraIndex = 1;
    Scene second = loadScene((dir / "cams.gltf").string(), o);
    EXPECT_TRUE(second.camera.orthographic);
    EXPECT_EQ(second.camera.xmag, 2.0);
    o.cameraIndex = 2;
    EXPECT_THROW(loadScene((dir / "cams.gltf").string(), o), Error);
}

TEST(Scene, InfiniteFarPlaneWhenZfarIsAbsent) {
    auto dir = test::tempDir("scene-zfar");
    nlohmann::json d = test::validGltf();
    d["cameras"][0]["perspective"].erase("zfar");
    test::writeFile(dir / "inf.gltf", d.dump());
    EXPECT_TRUE(std::isinf(loadScene((dir / "inf.gltf").string()).camera.zfar));
}

TEST(Scene, LightDefaults) {
    auto dir = test::tempDir("scene-light");
    nlohmann::json d = test::validGltf();
    d["extensions"]["KHR_lights_punctual"]["lights"][0] = {{"type", "spot"},
                                                           {"spot", nlohmann::json::object()}};
    test::writeFile(dir / "light.gltf", d.dump());
    Scene s = loadScene((dir / "light.gltf").string());
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].innerCone, 0.0);
    EXPECT_NEAR(s.lights[0].outerCone, kPi / 4, 1e-9);
    EXPECT_EQ(s.lights[0].intensity, glm::dvec3(1.0));
    EXPECT_EQ(s.lights[0].attenuation, glm::dvec3(0, 0, 1));
    EXPECT_EQ(s.lights[0].range, 0.0);
}

TEST(Scene, ValidBaseFileLoads) {
    auto dir = test::tempDir("scene-valid");
    test::writeFile(dir / "ok.gltf", test::validGltf().dump());
    EXPECT_EQ(errorOf((dir / "ok.gltf").string()), "");
}

TEST(Scene, EveryRejectionRuleNamesTheFileAndTheElement) {
    auto dir = test::tempDir("scene-reject");
    for (const test::BadScene& bad : test::badScenes()) {
        nlohmann::json d = test::validGltf();
        bad.edit(d);
        std::string path = (dir / "bad.gltf").string();
        test::writeFile(path, d.dump());
        std::string err = errorOf(path);
        ASSERT_FALSE(err.empty()) << bad.rule << ": was accepted";
        EXPECT_EQ(err.rfind(path + ": ", 0), 0u) << bad.rule << ": " << err;
        EXPECT_NE(err.find(bad.element), std::string::npos) << bad.rule << ": " << err;
        EXPECT_EQ(err.find('\n'), std::string::npos) << bad.rule << ": not one line: " << err;
    }
}

TEST(Scene, UnreadableAndMalformedFiles) {
    auto dir = test::tempDir("scene-malformed");
    std::string missing = (dir / "missing.gltf").string();
    EXPECT_EQ(errorOf(missing).rfind(missing + ": ", 0), 0u) << errorOf(missing);
    test::writeFile(dir / "broken.gltf", "{ \"asset\": ");
    std::string broken = (dir / "broken.gltf").string();
    EXPECT_EQ(errorOf(broken).rfind(broken + ": ", 0), 0u) << errorOf(broken);
    test::writeFile(dir / "broken.glb", "glTF not really");
    std::string glb = (dir / "broken.glb").string();
    EXPECT_EQ(errorOf(glb).rfind(glb + ": ", 0), 0u) << errorOf(glb);
}

// Real files from Khronos' samples, when ../shared/gltf-samples is present.
TEST(Scene, KhronosSampleModelsLoad) {
    std::filesystem::path samples = test::sourcePath("../shared/gltf-samples");
    if (!std::filesystem::exists(samples)) GTEST_SKIP() << samples << " is absent";
    int loaded = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(samples)) {
        if (entry.path().extension() != ".gltf") continue;
        Scene s = loadScene(entry.path().string());
        if (entry.path().filename() == "valid_full.gltf") {
            EXPECT_EQ(s.lights.size(), 1u); // a light and no mesh
        } else {
            EXPECT_GT(s.triangleCount(), 0u) << entry.path();
        }
        ++loaded;
        if (entry.path().filename() == "SimpleSparseAccessor.gltf") {
            double maxY = -1e9;
            for (const auto& p : s.positions)
                maxY = std::max(maxY, p.y);
            EXPECT_EQ(maxY, 4.0) << "sparse substitution not applied";
        }
        if (entry.path().filename() == "AnimatedTriangle.gltf") {
            // The animation is ignored, and the file has no lights: each said once.
            ASSERT_EQ(s.warnings.size(), 2u);
            EXPECT_NE(s.warnings[0].find("animations"), std::string::npos);
            EXPECT_NE(s.warnings[1].find("default key and fill"), std::string::npos);
            EXPECT_TRUE(s.defaultLights);
            EXPECT_EQ(s.lights.size(), 2u);
        }
    }
    EXPECT_GE(loaded, 10);
}

} // namespace
