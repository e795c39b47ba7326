#pragma once
// What phonglab puts in a lab program's uniforms (docs/lab-shaders.md): each uniform is bound to a quantity
// of the viewer's or the grader's state, by the framework's name or by --uniform NAME=QUANTITY, and written
// in the type the shader declares it with.
#include "lab/lab_program.h"
#include "scene/scene.h"

#include <glm/glm.hpp>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace pl {

enum class LabQuantity {
    Model,
    View,
    Projection,
    LightPosition,
    LightDirection,
    EyePosition,
    MaterialKd,
    MaterialKs,
    MaterialShininess,
    ObjectColor,
    Spot,        // 1 while the light is a spot (F), else 0
    CutoffDeg,   // the spot's cut-off (its outer cone), in degrees
    CutoffRad,   // the same in radians
    CosCutoff,   // its cosine
    Attenuation, // (kc, kl, kq)
    LightColor,  // color * intensity
    Ambient,     // the scene's ambient intensity, 0.25 in the lab
    // The bonus's full RGB model (docs/lab-shaders.md, "The bonus"): the material's four colors and the two
    // intensities. A uniform declared vec3 named material_kd or material_ks gets Kd or Ks, not the scalar.
    Ke,
    Ka,
    Kd,
    Ks,
    LightIntensity,   // color * intensity
    AmbientIntensity, // the scene's ambient intensity I_a
};

struct LabQuantityInfo {
    LabQuantity quantity;
    const char* name; // as --uniform takes it
    const char* what; // for --help and docs
};
const std::vector<LabQuantityInfo>& labQuantities();
std::optional<LabQuantity> parseLabQuantity(const std::string& name);

// Uniform name -> quantity: the framework's names (Model, View, ..., object_color, material_ke, material_ka)
// and the user's mappings. A uniform no binding names but named exactly as a quantity gets that quantity.
struct LabBinding {
    LabQuantity quantity = LabQuantity::Model;
    // For LabQuantity::Spot: the values the solution's own switch holds while the light is a spot and while
    // it is not (a flag compared with 0, 1 or 50, a bool, 1 and -1: docs/lab-shaders.md, "What is inferred").
    double on = 1.0, off = 0.0;
    // The light it describes: 0 the lab's (the scene's first), 1 and up the extra lights a solution declares
    // under names of its own. An array is filled element by element from this light on.
    int light = 0;
    LabBinding() = default;
    LabBinding(LabQuantity q, int lightIndex = 0) : quantity(q), light(lightIndex) {}
    bool operator==(const LabBinding&) const = default;
};
using LabBindings = std::map<std::string, LabBinding>;
LabBindings frameworkBindings();
// "NAME=QUANTITY" into bindings; false with `problem` set for a malformed one or an unknown quantity.
bool addLabBinding(LabBindings& bindings, const std::string& mapping, std::string& problem);

// A solution folder's own mappings, DIR/phonglab-uniforms.txt: NAME=QUANTITY lines, # comments. They add to
// `bindings` (and override the command line's, being the folder's own). No file: nothing changes. Returns
// "FILE:LINE: problem" lines, empty when all is well.
constexpr const char* kLabUniformsFile = "phonglab-uniforms.txt";
std::string addFolderLabBindings(LabBindings& bindings, const std::string& dir);

// The lab's material is a color and three scalars (the framework's uniforms); phonglab's is RGB. kd is the
// largest component of the diffuse color and object_color the diffuse color over kd, ks the largest
// component of the specular color: the lab's gray (0.5, 0.5, 0.5) is white at kd = ks = 0.5.
struct LabMaterial {
    glm::dvec3 objectColor{1.0};
    double kd = 0.5, ks = 0.5, shininess = 30.0;
    // The bonus's RGB constants: phonglab's own Ke, Ka, Kd and Ks.
    glm::dvec3 ke{0.0}, ka{0.5}, kdColor{0.5}, ksColor{0.5};
};
LabMaterial labMaterial(const Material& material);

// Everything a frame's uniforms come from.
struct LabFrameState {
    // View and Projection as phonglab's own pipelines have them (renderer.h: cameraView, cameraProjection),
    // so that the framework's Projection * View * Model * v_position lands where phonglab draws.
    glm::dmat4 view{1.0}, projection{1.0};
    glm::dvec3 eye{0.0};
    Light light; // the selected light (the viewer's Tab), the first for the grader
    glm::dvec3 ambient{0.25};
    std::optional<double> shininess; // the grader's diagnostic states override every material's
    // Lights past the first, for solutions that declare more than one (arrays, a second light under a name of
    // its own). An element no light fills gets labDarkLight's: it lights nothing.
    std::vector<Light> extraLights;
    // The grader's isolating states scale every material's kd and ks (kd = ks = 0: the ambient term alone).
    double kdScale = 1.0, ksScale = 1.0;
};
// The lab's light `index` of a frame: 0 the lab's own, then the extra lights, then dark ones.
const Light& labLight(const LabFrameState& frame, size_t index);
// How many lights the frame has, the lab's and its extra ones.
inline size_t labLightCount(const LabFrameState& frame) {
    return 1 + frame.extraLights.size();
}
// The quantities a light array's elements are filled with, one light each.
bool isPerLightQuantity(LabQuantity q);
struct LabDrawState {
    glm::dmat4 model{1.0};
    LabMaterial material;
};

// The binding a uniform is filled with: its own in `bindings`, else the quantity of its very name
// (material_kd and material_ks declared as vectors become the bonus's Kd and Ks); none for a uniform of the
// student's own.
std::optional<LabBinding> labBindingOf(const LabUniform& uniform, const LabBindings& bindings);

// Whether the program declares the bonus's RGB constants (docs/lab-shaders.md, "The bonus"): a uniform filled
// with Ke, Ka, Kd or Ks as a vector.
bool declaresLabBonus(const LabProgram& program, const LabBindings& bindings);

// The program's uniforms that no binding names, or whose type cannot hold its quantity ("NAME (why)").
std::vector<std::string> unfilledLabUniforms(const LabProgram& program, const LabBindings& bindings);

// Writes every bound uniform of the program into `block` (program.blockSize bytes); the rest stay 0.
void writeLabUniforms(const LabProgram& program, const LabBindings& bindings, const LabFrameState& frame,
                      const LabDrawState& draw, std::span<unsigned char> block);

} // namespace pl
