#include "bad_scenes.h"
#include "core/constants.h"
#include "core/error.h"
#include "render/gpu_textures.h"
#include "helpers.h"
#include "core/image.h"
#include "scene/obj_scene.h"
#include "scene/scene.h"
#include "scene/load_scene.h"

#include <gtest/gtest.h>

#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

namespace {

using namespace pl;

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
    for (const std::string& name : test::kScenes) {
        Scene s = loadScene(test::sourcePath("scenes/" + name + ".gltf"));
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
    if (!std::filesystem::exists(samples)) PL_SKIP_UNLESS_CI(samples << " is absent");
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

namespace {

// The valid triangle with texture coordinates (0,0), (1,0), (0,1), a file tangent +X, normal +Z, and a base
// color texture under `transform` (KHR_texture_transform's members).
pl::Scene transformedTriangle(const nlohmann::json& transform) {
    nlohmann::json d = test::validGltf();
    const std::vector<float> floats = {-1, -1, 0, 1, -1, 0, 0, 1, 0,          // POSITION
                                       0,  0,  1, 0, 0,  1, 0, 0, 1,          // NORMAL
                                       1,  0,  0, 1, 1,  0, 0, 1, 1, 0, 0, 1, // TANGENT
                                       0,  0,  1, 0, 0,  1};                  // TEXCOORD_0
    d["buffers"][0] = {{"byteLength", floats.size() * 4}, {"uri", test::bufferUri(floats)}};
    d["bufferViews"] = {{{"buffer", 0}, {"byteLength", 36}},
                        {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 36}},
                        {{"buffer", 0}, {"byteOffset", 72}, {"byteLength", 48}},
                        {{"buffer", 0}, {"byteOffset", 120}, {"byteLength", 24}}};
    d["accessors"] = {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                      {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                      {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}},
                      {{"bufferView", 3}, {"componentType", 5126}, {"count", 3}, {"type", "VEC2"}}};
    d["meshes"][0]["primitives"][0]["attributes"] = {
        {"POSITION", 0}, {"NORMAL", 1}, {"TANGENT", 2}, {"TEXCOORD_0", 3}};
    // A 2x2 black PNG: the texture's contents do not matter here.
    const std::vector<unsigned char> png = pl::encodePng(pl::Image(2, 2));
    d["images"] = {{{"uri", "data:image/png;base64," + test::base64(png)}}};
    d["textures"] = {{{"source", 0}}};
    d["materials"][0]["pbrMetallicRoughness"] = {
        {"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}}}};
    d["materials"][0]["normalTexture"] = {{"index", 0}};
    d["materials"][0]["occlusionTexture"] = {{"index", 0}};
    const std::string text = d.dump();
    return pl::loadSceneFromMemory("transform.gltf", reinterpret_cast<const unsigned char*>(text.data()),
                                   text.size(), ".");
}

glm::dvec2 uvOfCorner(const pl::Scene& s, size_t corner) {
    return s.texCoords[s.indices[corner]];
}

} // namespace

// uv' = T R S uv with R = [cos sin; -sin cos], from hand-derived numbers: offset (0.1, 0.2), rotation pi/2,
// scale (2, 3) take (1, 0) to (0.1, -1.8) and (0, 1) to (3.1, 0.2).
TEST(TextureTransform, OffsetRotationAndScaleFromHandDerivedNumbers) {
    pl::Scene s = transformedTriangle({{"offset", {0.1, 0.2}}, {"rotation", kPi / 2}, {"scale", {2, 3}}});
    ASSERT_EQ(s.texCoords.size(), s.positions.size());
    const glm::dvec2 want[3] = {{0.1, 0.2}, {0.1, -1.8}, {3.1, 0.2}};
    for (size_t c = 0; c < 3; ++c) {
        EXPECT_NEAR(uvOfCorner(s, c).x, want[c].x, 1e-6) << "corner " << c;
        EXPECT_NEAR(uvOfCorner(s, c).y, want[c].y, 1e-6) << "corner " << c;
    }
}

// A rotation turns a file's tangent along: rotated by pi/2, the new dP/du' of the triangle is +Y (the old
// bitangent), its bitangent on the same side.
TEST(TextureTransform, RotationTurnsTheFilesTangents) {
    pl::Scene s = transformedTriangle({{"rotation", kPi / 2}});
    ASSERT_EQ(s.tangents.size(), s.positions.size());
    for (size_t c = 0; c < 3; ++c) {
        const glm::dvec4 t = s.tangents[s.indices[c]];
        EXPECT_NEAR(glm::distance(glm::dvec3(t), glm::dvec3(0, 1, 0)), 0.0, 1e-9) << "corner " << c;
        EXPECT_EQ(t.w, 1.0);
    }
    pl::Scene plain = transformedTriangle({{"offset", {0.5, 0.5}}});
    EXPECT_EQ(plain.tangents[plain.indices[0]], glm::dvec4(1, 0, 0, 1)) << "an offset turns nothing";
}

// Khronos' conformance model: each transformed quad has its markers where the arrow of Arrow.png must point.
// The coordinates the loader gives a green ("Correct") marker's position lie on the arrow's axis past its tip
// (u = v, beyond 0.69); a red ("Error") marker's do not. Positions are the file's node translations, read
// here independently of the loader.
TEST(TextureTransform, ConformanceModelsArrowsPointAtTheirGreenMarkers) {
    std::filesystem::path file =
        test::sourcePath("../shared/real-models/TextureTransformTest/TextureTransformTest.gltf");
    if (!std::filesystem::exists(file)) PL_SKIP_UNLESS_CI(file << " is absent");
    const nlohmann::json doc = nlohmann::json::parse(test::readFile(file));
    pl::Scene s = loadScene(file.string());
    // The coordinates at world point (x, y) of the draw with material `name`, from its first triangle's
    // affine map (the quads are planar, at z = 0).
    auto uvAt = [&](const std::string& name, double x, double y) {
        for (const pl::Draw& d : s.draws) {
            if (s.materials[d.material].name != name) continue;
            const glm::dvec3 a = s.positions[s.indices[d.firstIndex]],
                             b = s.positions[s.indices[d.firstIndex + 1]],
                             c = s.positions[s.indices[d.firstIndex + 2]];
            const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
            const double wb = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / det;
            const double wc = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
            return (1 - wb - wc) * uvOfCorner(s, d.firstIndex) + wb * uvOfCorner(s, d.firstIndex + 1) +
                   wc * uvOfCorner(s, d.firstIndex + 2);
        }
        ADD_FAILURE() << "no draw with material " << name;
        return glm::dvec2(0.0);
    };
    auto marker = [&](const std::string& quad, const std::string& name) {
        glm::dvec2 at(0.0);
        for (const auto& node : doc["nodes"])
            if (node["name"] == quad || node["name"] == name)
                at += glm::dvec2(node["translation"][0].get<double>(), node["translation"][1].get<double>());
        return at;
    };
    auto onArrow = [](glm::dvec2 uv) { return std::abs(uv.x - uv.y) < 0.05 && uv.x > 0.69 && uv.x < 0.85; };
    int checked = 0;
    for (const char* quad : {"Rotation", "Scale", "All"}) {
        const glm::dvec2 p = marker(quad, std::string(quad) + " - Correct");
        const glm::dvec2 uv = uvAt(quad, p.x, p.y);
        EXPECT_TRUE(onArrow(uv)) << quad << ": the green marker is at uv (" << uv.x << ", " << uv.y << ")";
        ++checked;
    }
    const glm::dvec2 error = marker("Rotation", "Rotation - Error");
    const glm::dvec2 uv = uvAt("Rotation", error.x, error.y);
    EXPECT_FALSE(onArrow(uv)) << "the arrow points at the red marker: the rotation turns the wrong way";
    EXPECT_EQ(checked, 3);
}

namespace {

pl::Scene objFromText(const std::string& text) {
    return pl::loadObj("test.obj", std::vector<unsigned char>(text.begin(), text.end()), ".", ".");
}

// A unit cube without normals: six quads, in OBJ's order.
const char* kCubeObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                       "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

// Every corner's normal, as the triangles see it.
std::vector<glm::dvec3> cornerNormals(const pl::Scene& s) {
    std::vector<glm::dvec3> out;
    for (uint32_t i : s.indices)
        out.push_back(s.normals[i]);
    return out;
}

} // namespace

// An OBJ without normals or smoothing groups is smoothed across edges under 60 degrees: a box keeps its
// edges (every corner has its face's normal), an octagonal prism's sides (45 degrees apart) are smooth.
TEST(ObjNormals, WithoutNormalsOrGroupsSmoothUnderTheCreaseAngle) {
    pl::Scene cube = objFromText(kCubeObj);
    ASSERT_EQ(cube.triangleCount(), 12u);
    const std::vector<glm::dvec3> n = cornerNormals(cube);
    for (size_t c = 0; c < n.size(); ++c)
        EXPECT_NEAR(glm::distance(n[c], cube.faceNormals[c / 3]), 0.0, 1e-12) << "corner " << c;
    std::string prism;
    for (int i = 0; i < 8; ++i) {
        const double a = 2 * kPi * i / 8;
        prism += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 0\n";
        prism += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 1\n";
    }
    for (int i = 0; i < 8; ++i) {
        const int a = 2 * i + 1, b = 2 * ((i + 1) % 8) + 1;
        prism += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(b + 1) + " " +
                 std::to_string(a + 1) + "\n";
    }
    pl::Scene smooth = objFromText(prism);
    for (size_t c = 0; c < smooth.indices.size(); ++c) {
        const glm::dvec3 p = smooth.positions[smooth.indices[c]], normal = smooth.normals[smooth.indices[c]];
        // The smooth normal at a side vertex is the radial direction.
        EXPECT_NEAR(glm::distance(normal, glm::normalize(glm::dvec3(p.x, p.y, 0))), 0.0, 1e-6)
            << "corner " << c;
    }
}

// Smoothing groups are followed: faces in one group share their normals, `s off` faces keep their own.
TEST(ObjNormals, SmoothingGroupsAreFollowed) {
    const std::string corner = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
    pl::Scene grouped = objFromText(corner + "s 1\nf 1 2 3\nf 1 4 2\n");
    const glm::dvec3 shared = glm::normalize(glm::dvec3(0, 1, 1)); // mean of +Z and +Y, equal areas
    for (size_t c : {0u, 1u, 3u, 5u}) // the corners on v1 and v2, shared by both faces
        EXPECT_NEAR(glm::distance(grouped.normals[grouped.indices[c]], shared), 0.0, 1e-12) << "corner " << c;
    pl::Scene off = objFromText(corner + "s 1\nf 1 2 3\ns off\nf 1 4 2\n");
    const std::vector<glm::dvec3> n = cornerNormals(off);
    for (size_t c = 3; c < 6; ++c)
        EXPECT_NEAR(glm::distance(n[c], off.faceNormals[1]), 0.0, 1e-12)
            << "an s off face is flat: corner " << c;
    pl::Scene filed = objFromText(corner + "vn 1 0 0\nf 1//1 2//1 3//1\n");
    EXPECT_EQ(filed.normals[filed.indices[0]], glm::dvec3(1, 0, 0)) << "a file's normals stay the file's";
}

// The host-side values both renderers inherit from the loader, from numbers derived by hand (the reference
// cannot see them: it reads the same loader). docs/testing.md, "Loader tests".
TEST(LoaderValues, SpotDirectionIsTheNodesMinusZTurnedScaledAndMadeUnit) {
    nlohmann::json d = test::validGltf();
    // TRS: scale (2, 3, 0.5) then 90 degrees about +X: -Z becomes (0, 0, -0.5), then (0, 0.5, 0); made unit.
    d["nodes"][1]["rotation"] = {std::sin(kPi / 4), 0, 0, std::cos(kPi / 4)};
    d["nodes"][1]["scale"] = {2, 3, 0.5};
    d["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = {0.5, 0.25, 1};
    d["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 4;
    const std::string text = d.dump();
    pl::Scene s = pl::loadSceneFromMemory("light.gltf", reinterpret_cast<const unsigned char*>(text.data()),
                                          text.size(), ".");
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_NEAR(glm::distance(s.lights[0].direction, glm::dvec3(0, 1, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(s.lights[0].direction), 1.0, 1e-15);
    EXPECT_EQ(s.lights[0].intensity, glm::dvec3(2, 1, 4)) << "intensity is the color times the intensity";
}

TEST(LoaderValues, EmissiveStrengthMultipliesTheEmissiveFactor) {
    nlohmann::json d = test::validGltf();
    d["materials"][0]["emissiveFactor"] = {0.5, 0.25, 0.125};
    d["materials"][0]["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}};
    d["extensionsUsed"].push_back("KHR_materials_emissive_strength");
    const std::string text = d.dump();
    pl::Scene s = pl::loadSceneFromMemory(
        "emissive.gltf", reinterpret_cast<const unsigned char*>(text.data()), text.size(), ".");
    EXPECT_EQ(s.materials[0].emissive, glm::dvec3(2, 1, 0.5));
}

// Color maps are sRGB, data maps linear; a texture's row 0 is its image's top row, at v = 0.
TEST(LoaderValues, ColorMapsAreSrgbDataMapsLinearAndRowZeroIsTheTop) {
    pl::Scene s = transformedTriangle({{"offset", {0, 0}}});
    const pl::Material& m = s.materials[0];
    ASSERT_GE(m.baseColorTexture, 0);
    ASSERT_GE(m.normalTexture, 0);
    ASSERT_GE(m.occlusionTexture, 0);
    EXPECT_TRUE(s.textures[size_t(m.baseColorTexture)].image->srgb);
    EXPECT_FALSE(s.textures[size_t(m.normalTexture)].image->srgb);
    EXPECT_FALSE(s.textures[size_t(m.occlusionTexture)].image->srgb);
    pl::Image picture(2, 2);
    picture.at(0, 0)[0] = 1.0f; // top-left red, the rest black
    const std::vector<unsigned char> png = pl::encodePng(picture);
    pl::Rgba8Image decoded = pl::decodeTexture("corner.png", png);
    EXPECT_EQ(decoded.rgba[0], 255) << "row 0 first";
    EXPECT_EQ(decoded.rgba[4 * 2], 0);
    pl::SceneTexture tex;
    tex.image = std::make_shared<const pl::TextureLevels>(
        pl::buildMipChain(std::make_shared<const pl::Rgba8Image>(decoded), true, "corner.png"));
    tex.sampler.magLinear = false;
    EXPECT_NEAR(pl::sampleTexture(tex, glm::dvec2(0.25, 0.25), 0.0).r, 1.0, 1e-12) << "v = 0 is the top";
    EXPECT_NEAR(pl::sampleTexture(tex, glm::dvec2(0.25, 0.75), 0.0).r, 0.0, 1e-12);
}

// A device whose images are smaller than a scene's texture refuses the scene with one line, before any
// Vulkan object is made (lavapipe allows 16384, the loader's own limit, so the check is driven here).
TEST(LoaderValues, ATexturePastTheDevicesImageLimitIsRefusedByName) {
    pl::Scene s = transformedTriangle({{"offset", {0, 0}}});
    EXPECT_NO_THROW(pl::requireTexturesFit(s, 16384, "lavapipe"));
    try {
        pl::requireTexturesFit(s, 1, "a small device");
        ADD_FAILURE() << "a 2x2 texture fits a device of 1x1 images";
    } catch (const pl::Error& e) {
        EXPECT_STREQ(e.what(), "transform.gltf: images[0]: texture 2x2 is larger than a small device allows "
                               "(maxImageDimension2D 1)");
    }
}

namespace {

pl::Scene loadText(const std::string& text) {
    return pl::loadSceneFromMemory("embedded.gltf", reinterpret_cast<const unsigned char*>(text.data()),
                                   text.size(), ".");
}

} // namespace

// A buffer embedded as base64 is decoded by phonglab where the text is plain (docs/scenes.md), by tinygltf
// where it is written otherwise: every spelling gives the same triangle, padded or not.
TEST(Gltf, EmbeddedBuffersReadTheSameHoweverTheyAreWritten) {
    const pl::Scene plain = loadText(test::validGltf().dump());
    ASSERT_EQ(plain.positions.size(), 3u);
    std::vector<std::string> spellings;
    // "\/" in place of "/": the JSON string is the same, the text is not.
    std::string escaped = test::validGltf().dump();
    const size_t slash = escaped.find("application/octet-stream");
    escaped.replace(slash + 11, 1, "\\/");
    spellings.push_back(escaped);
    nlohmann::json d = test::validGltf();
    d["buffers"][0]["uri"] =
        "data:application/gltf-buffer;base64," + d["buffers"][0]["uri"].get<std::string>().substr(
                                                     std::strlen("data:application/octet-stream;base64,"));
    spellings.push_back(d.dump());
    // The same data twice (two buffers, one text): both left to tinygltf.
    d = test::validGltf();
    d["buffers"].push_back(d["buffers"][0]);
    spellings.push_back(d.dump());
    // One and two bytes of padding ("=" and "=="): 37 and 38 bytes, the triangle in the first 36.
    for (int extra : {1, 2}) {
        std::vector<unsigned char> bytes(36 + size_t(extra), 7);
        const float corners[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
        std::memcpy(bytes.data(), corners, 36);
        d = test::validGltf();
        d["buffers"][0] = {{"byteLength", 36 + extra},
                           {"uri", "data:application/octet-stream;base64," + test::base64(bytes)}};
        ASSERT_EQ(d["buffers"][0]["uri"].get<std::string>().back(), '=');
        spellings.push_back(d.dump());
    }
    for (const std::string& text : spellings) {
        const pl::Scene s = loadText(text);
        EXPECT_EQ(s.positions, plain.positions) << text.substr(0, 120);
    }
}

TEST(Gltf, EmbeddedBuffersThatAreWrongFailAsBefore) {
    // A byteLength the data does not have, and a symbol that is not base64: tinygltf's errors, as before.
    nlohmann::json d = test::validGltf();
    d["buffers"][0]["byteLength"] = 40;
    EXPECT_THROW(loadText(d.dump()), pl::Error);
    d = test::validGltf();
    std::string uri = d["buffers"][0]["uri"];
    uri[uri.size() - 5] = '*';
    d["buffers"][0]["uri"] = uri;
    EXPECT_THROW(loadText(d.dump()), pl::Error);
    // The name phonglab gives a decoded buffer cannot be written by a file: it is a URI with a scheme.
    d = test::validGltf();
    d["buffers"][0]["uri"] = "phonglab-embedded:0";
    try {
        loadText(d.dump());
        ADD_FAILURE() << "a buffer named phonglab-embedded:0 loaded";
    } catch (const pl::Error& e) {
        EXPECT_NE(std::string(e.what()).find("buffers[0].uri"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("scheme"), std::string::npos) << e.what();
    }
}
