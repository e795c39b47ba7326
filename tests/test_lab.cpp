// Lab shaders (docs/lab-shaders.md): the relaxed compile, its interface checks, and the uniforms written in
// the types a student declares. Grading itself is tests/test_grade.py, as a teacher runs it.
#include "lab/lab_program.h"
#include "lab/lab_reference.h"
#include "lab/lab_renderer.h"
#include "lab/lab_uniforms.h"
#include "scene/load_scene.h"

#include "helpers.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace {

const char* kVertex = R"(#version 330
layout(location = 0) in vec3 v_position;
uniform mat4 Model;
uniform mat4 View;
uniform mat4 Projection;
out vec3 world_position;
void main() {
    world_position = (Model * vec4(v_position, 1.0)).xyz;
    gl_Position = Projection * View * Model * vec4(v_position, 1.0);
}
)";

// A folder with the two files; `fragment` is the fragment shader's text.
std::filesystem::path labFolder(const std::string& name, const std::string& fragment,
                                const std::string& vertex = kVertex) {
    auto dir = std::filesystem::temp_directory_path() / ("phonglab-lab-" + name);
    std::filesystem::create_directories(dir);
    std::ofstream(dir / pl::kLabVertexFile) << vertex;
    std::ofstream(dir / pl::kLabFragmentFile) << fragment;
    return dir;
}

const pl::LabUniform* find(const pl::LabProgram& p, const std::string& name) {
    for (const pl::LabUniform& u : p.uniforms)
        if (u.name == name) return &u;
    return nullptr;
}

template <class T> T read(const std::vector<unsigned char>& block, uint32_t offset) {
    T value;
    std::memcpy(&value, block.data() + offset, sizeof value);
    return value;
}

TEST(LabShaders, UniformsAreWrittenInTheTypesTheShaderDeclares) {
    auto dir = labFolder("types", R"(#version 330
in vec3 world_position;
uniform int material_shininess;
uniform bool spot_on;
uniform vec4 light_position;
uniform vec3 material_kd;
uniform float cut;
uniform uint count;
layout(location = 0) out vec4 out_color;
void main() {
    out_color = vec4(material_kd * float(material_shininess + int(count)) * cut, spot_on ? 1.0 : 0.0)
              + light_position;
}
)");
    pl::LabProgram program = pl::compileLabProgram(dir.string());
    ASSERT_TRUE(program.ok()) << program.errors;
    pl::LabBindings bindings = pl::frameworkBindings();
    std::string problem;
    ASSERT_TRUE(pl::addLabBinding(bindings, "spot_on=spot", problem)) << problem;
    ASSERT_TRUE(pl::addLabBinding(bindings, "cut=cutoff_deg", problem)) << problem;
    ASSERT_TRUE(pl::addLabBinding(bindings, "count=material_shininess", problem)) << problem;
    EXPECT_TRUE(pl::unfilledLabUniforms(program, bindings).empty());

    pl::LabFrameState frame;
    frame.light.type = pl::LightType::Spot;
    frame.light.position = {1.0, 2.0, 3.0};
    frame.light.outerCone = 0.5235987755982988;
    frame.view[3] = glm::dvec4(0.0, 0.0, -5.0, 1.0);
    pl::LabDrawState draw;
    draw.model[3] = glm::dvec4(7.0, 8.0, 9.0, 1.0);
    draw.material = {glm::dvec3(1.0), 0.25, 0.5, 30.0};
    draw.material.kdColor = {0.1, 0.2, 0.3};
    std::vector<unsigned char> block(program.blockSize, 0xAB);
    pl::writeLabUniforms(program, bindings, frame, draw, block);

    EXPECT_EQ(read<int32_t>(block, find(program, "material_shininess")->offset), 30);
    EXPECT_EQ(read<uint32_t>(block, find(program, "count")->offset), 30u);
    EXPECT_EQ(read<uint32_t>(block, find(program, "spot_on")->offset), 1u);
    EXPECT_FLOAT_EQ(read<float>(block, find(program, "cut")->offset), 30.0f);
    const uint32_t kd =
        find(program, "material_kd")->offset; // declared a vec3: the bonus's Kd, not the scalar
    for (int i = 0; i < 3; ++i)
        EXPECT_FLOAT_EQ(read<float>(block, kd + 4 * uint32_t(i)), 0.1f * float(i + 1));
    const uint32_t light = find(program, "light_position")->offset; // a point: w = 1
    EXPECT_FLOAT_EQ(read<float>(block, light + 8), 3.0f);
    EXPECT_FLOAT_EQ(read<float>(block, light + 12), 1.0f);
    const uint32_t model = find(program, "Model")->offset; // column-major, 16 bytes a column
    EXPECT_FLOAT_EQ(read<float>(block, model + 48), 7.0f);
    EXPECT_FLOAT_EQ(read<float>(block, model + 56), 9.0f);
    EXPECT_FLOAT_EQ(read<float>(block, find(program, "View")->offset + 56), -5.0f);
}

// The bonus's full RGB model (docs/lab-shaders.md, "The bonus"): material_ke, material_ka, material_kd and
// material_ks declared vec3 get the material's colors, light_intensity and ambient_intensity their RGB values
// by their very names, and a scalar material_ks keeps the lab's scalar.
TEST(LabShaders, TheBonusRgbConstantsAreFilledByName) {
    auto dir = labFolder("bonus", R"(#version 330
in vec3 world_position;
uniform vec3 material_ke;
uniform vec3 material_ka;
uniform vec3 material_kd;
uniform float material_ks;
uniform vec3 ks;
uniform vec3 light_intensity;
uniform vec3 ambient_intensity;
layout(location = 0) out vec4 out_color;
void main() {
    out_color = vec4(material_ke + material_ka * ambient_intensity + material_kd * light_intensity +
                     ks * material_ks, 1.0);
}
)");
    pl::LabProgram program = pl::compileLabProgram(dir.string());
    ASSERT_TRUE(program.ok()) << program.errors;
    const pl::LabBindings bindings = pl::frameworkBindings();
    EXPECT_TRUE(pl::unfilledLabUniforms(program, bindings).empty());
    pl::Material m;
    m.emissive = {0.05, 0.0, 0.02};
    m.ambient = {0.2, 0.1, 0.05};
    m.diffuse = {0.8, 0.3, 0.2};
    m.specular = {1.0, 1.0, 1.0};
    pl::LabDrawState draw;
    draw.material = pl::labMaterial(m);
    pl::LabFrameState frame;
    frame.light.intensity = {1.0, 0.9, 0.7};
    frame.ambient = {0.3, 0.25, 0.2};
    std::vector<unsigned char> block(program.blockSize, 0xAB);
    pl::writeLabUniforms(program, bindings, frame, draw, block);
    auto vec3At = [&](const char* name) {
        const uint32_t at = find(program, name)->offset;
        return glm::dvec3(read<float>(block, at), read<float>(block, at + 4), read<float>(block, at + 8));
    };
    auto near = [](const glm::dvec3& a, const glm::dvec3& b) { return glm::length(a - b) < 1e-6; };
    EXPECT_TRUE(near(vec3At("material_ke"), m.emissive));
    EXPECT_TRUE(near(vec3At("material_ka"), m.ambient));
    EXPECT_TRUE(near(vec3At("material_kd"), m.diffuse));
    EXPECT_TRUE(near(vec3At("ks"), m.specular));
    EXPECT_TRUE(near(vec3At("light_intensity"), frame.light.intensity));
    EXPECT_TRUE(near(vec3At("ambient_intensity"), frame.ambient));
    EXPECT_FLOAT_EQ(read<float>(block, find(program, "material_ks")->offset), 1.0f); // the lab's scalar ks
}

TEST(LabShaders, UniformsNoQuantityFillsAreListed) {
    auto dir = labFolder("unfilled", R"(#version 330
in vec3 world_position;
uniform float my_switch;
uniform float Projection2;
uniform vec2 object_color;
layout(location = 0) out vec4 out_color;
void main() { out_color = vec4(my_switch + Projection2, object_color, 1.0); }
)");
    pl::LabProgram program = pl::compileLabProgram(dir.string());
    ASSERT_TRUE(program.ok()) << program.errors;
    std::vector<std::string> unfilled = pl::unfilledLabUniforms(program, pl::frameworkBindings());
    ASSERT_EQ(unfilled.size(), 3u);
    std::string all;
    for (const std::string& u : unfilled)
        all += u + "\n";
    EXPECT_NE(all.find("my_switch (no quantity"), std::string::npos) << all;
    EXPECT_NE(all.find("object_color (vec2 cannot hold a vec3)"), std::string::npos) << all;
}

TEST(LabShaders, VaryingsMatchByNameWhateverTheOrder) {
    // The fragment shader reads the vertex shader's second output only: one location on both sides.
    auto dir = labFolder("order", R"(#version 330
in vec3 world_normal;
layout(location = 0) out vec4 out_color;
void main() { out_color = vec4(world_normal, 1.0); }
)",
                         R"(#version 330
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
out vec3 world_position;
out vec3 world_normal;
void main() { world_position = v_position; world_normal = v_normal; gl_Position = vec4(v_position, 1.0); }
)");
    pl::LabProgram program = pl::compileLabProgram(dir.string());
    ASSERT_TRUE(program.ok()) << program.errors;
    auto location = [](const std::vector<uint32_t>& spirv, const std::string& name) {
        // OpName %id "name" then OpDecorate %id Location N, read from the words.
        uint32_t id = 0;
        for (size_t i = 5; i < spirv.size(); i += spirv[i] >> 16) {
            const uint32_t op = spirv[i] & 0xFFFF;
            if (op == 5 && std::string(reinterpret_cast<const char*>(&spirv[i + 2])) == name)
                id = spirv[i + 1];
            if (op == 71 && id && spirv[i + 1] == id && spirv[i + 2] == 30) return int(spirv[i + 3]);
        }
        return -1;
    };
    EXPECT_GE(location(program.fragmentSpirv, "world_normal"), 0);
    EXPECT_EQ(location(program.fragmentSpirv, "world_normal"), location(program.vertexSpirv, "world_normal"));
}

TEST(LabShaders, InterfacesPhonglabCannotFeedAreRefused) {
    struct Case {
        const char* name;
        const char* fragment;
        const char* error;
    };
    const Case cases[] = {
        {"sampler",
         "#version 330\nuniform sampler2D tex;\nout vec4 c;\nvoid main() { c = texture(tex, vec2(0.5)); }\n",
         "textures are not bound"},
        {"block",
         "#version 330\nuniform Light { vec3 p; } light;\nout vec4 c;\nvoid main() { c = vec4(light.p, 1.0); "
         "}\n",
         "fills loose uniforms only"},
        {"syntax", "#version 330\nout vec4 c;\nvoid main() { c = vec4(undefined_thing); }\n",
         "FragmentShader.glsl:3: 'undefined_thing'"},
    };
    for (const Case& c : cases) {
        pl::LabProgram program = pl::compileLabProgram(labFolder(c.name, c.fragment).string());
        EXPECT_NE(program.errors.find(c.error), std::string::npos) << c.name << ": " << program.errors;
    }
    pl::LabProgram missing = pl::compileLabProgram("/nonexistent/lab");
    EXPECT_NE(missing.errors.find("not a folder"), std::string::npos) << missing.errors;
}

TEST(LabShaders, MappingsAreCheckedAndFolderFilesNamed) {
    pl::LabBindings bindings = pl::frameworkBindings();
    std::string problem;
    EXPECT_FALSE(pl::addLabBinding(bindings, "spot", problem));
    EXPECT_FALSE(pl::addLabBinding(bindings, "spot=", problem));
    EXPECT_FALSE(pl::addLabBinding(bindings, "s=nonsense", problem));
    EXPECT_NE(problem.find("unknown quantity 'nonsense'"), std::string::npos) << problem;
    auto dir = labFolder("mappings", "");
    std::ofstream(dir / pl::kLabUniformsFile)
        << "# mine\nspot_on = spot\n\ncut=cutoff_rad # radians\nbad line\n";
    std::string errors = pl::addFolderLabBindings(bindings, dir.string());
    EXPECT_NE(errors.find(std::string(pl::kLabUniformsFile) + ":5: "), std::string::npos) << errors;
    EXPECT_EQ(bindings.count("cut"), 1u);
}

TEST(LabShaders, TheLabsGrayIsWhiteAtHalfKdAndKs) {
    pl::Material gray;
    gray.diffuse = glm::dvec3(0.5);
    gray.specular = glm::dvec3(0.5);
    gray.shininess = 30;
    pl::LabMaterial m = pl::labMaterial(gray);
    EXPECT_EQ(m.objectColor, glm::dvec3(1.0));
    EXPECT_EQ(m.kd, 0.5);
    EXPECT_EQ(m.ks, 0.5);
    pl::Light light;
    // Two ambients, four attenuation forms kept or dropped in spot mode, Blinn or Phong.
    EXPECT_EQ(pl::labInterpretations(light).size(), 32u);
    light.intensity = glm::dvec3(0.6);
    EXPECT_EQ(pl::labInterpretations(light).size(), 64u);
    // Constants found from a frame add readings, after the lab's own.
    pl::LabFit fit;
    fit.ambientScale = 1.2;
    fit.blinnAttenuation = glm::dvec3(1.0, 0.2, 0.1);
    const std::vector<pl::LabInterpretation> fitted = pl::labInterpretations(light, fit);
    EXPECT_EQ(fitted.front(), pl::labInterpretations(light).front());
    EXPECT_GT(fitted.size(), 64u);
    size_t bonus = 0, evidence = 0;
    for (const pl::LabMistakeInfo& info : pl::labMistakes()) {
        bonus += info.bonus;
        evidence += !info.reference;
    }
    EXPECT_EQ(pl::labMistakes().size() - bonus - evidence, 17u); // the lab's with references of their own
    EXPECT_EQ(evidence, 7u);                                     // those its frames show without one
    EXPECT_EQ(bonus, 4u);                                        // and the bonus's four
}

// The grader's frames come from the lab's color without its terms (the fast path every reading of every pixel
// takes); the reports' worst pixels from its terms. Both must say the same, in every reading and mistake.
TEST(LabShaders, TheLabsColorIsTheSumOfItsTerms) {
    pl::LoadOptions load;
    load.defaultLights = true;
    pl::Scene scene = pl::loadScene(test::sourcePath("scenes/lab08.gltf"), load);
    const pl::LabGeometry geometry = pl::labGeometry(scene, 32, 24);
    pl::Light spot = scene.lights.front();
    spot.type = pl::LightType::Spot;
    spot.direction = glm::dvec3(0, -1, 0);
    for (const pl::Light& light : {scene.lights.front(), spot}) {
        const pl::LabFrameState frame = pl::labFrameState(scene, scene.camera, light, 32.0 / 24.0);
        pl::LabFit fit;
        fit.ambientScale = 1.2;
        fit.blinnAttenuation = glm::dvec3(1.0, 0.2, 0.1);
        const std::vector<pl::LabInterpretation> readings = pl::labInterpretations(light, fit);
        for (const pl::LabMistakeInfo& m : pl::labMistakes()) {
            if (!m.reference || m.mistake == pl::LabMistake::PerVertex) continue;
            for (size_t r = 0; r < readings.size(); r += 7) {
                const pl::Image image =
                    pl::renderLabReference(scene, geometry, frame, readings[r], m.mistake);
                for (uint32_t y = 0; y < 24; ++y)
                    for (uint32_t x = 0; x < 32; ++x) {
                        const pl::LabPixelTerms terms =
                            pl::labPixelTerms(scene, geometry, frame, readings[r], x, y, m.mistake);
                        if (!terms.hit) continue;
                        for (int c = 0; c < 3; ++c)
                            // The image holds float: its rounding, relative to the value.
                            ASSERT_NEAR(image.at(x, y)[c], terms.total()[c],
                                        1e-6 * std::max(1.0, std::abs(terms.total()[c])))
                                << m.name << ", " << pl::describe(readings[r]) << ", pixel " << x << "," << y;
                    }
            }
        }
    }
}

} // namespace
