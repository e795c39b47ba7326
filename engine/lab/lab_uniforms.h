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
using LabBindings = std::map<std::string, LabQuantity>;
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
};
struct LabDrawState {
    glm::dmat4 model{1.0};
    LabMaterial material;
};

// Whether the program declares the bonus's RGB constants (docs/lab-shaders.md, "The bonus"): a uniform filled
// with Ke, Ka, Kd or Ks as a vector.
bool declaresLabBonus(const LabProgram& program, const LabBindings& bindings);

// The program's uniforms that no binding names, or whose type cannot hold its quantity ("NAME (why)").
std::vector<std::string> unfilledLabUniforms(const LabProgram& program, const LabBindings& bindings);

// Writes every bound uniform of the program into `block` (program.blockSize bytes); the rest stay 0.
void writeLabUniforms(const LabProgram& program, const LabBindings& bindings, const LabFrameState& frame,
                      const LabDrawState& draw, std::span<unsigned char> block);

} // namespace pl
