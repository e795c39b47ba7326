#pragma once
// What a student's own uniforms mean, read from how the shader uses them (docs/lab-shaders.md, "What is
// inferred"): a switch compared against a constant is the spot switch with that constant as "on" or "off", a
// float given to radians() is a cut-off in degrees, one given to cos() radians, one compared with a dot
// product a cosine; a vec3 named for a light's position or direction is that light's, a second one a second
// light's. Each uniform gets its candidates in the order the text suggests them; the grader keeps the
// combination its frames support (lab_grade.h).
#include "lab/lab_program.h"
#include "lab/lab_uniforms.h"

#include <string>
#include <vector>

namespace pl {

struct LabCandidate {
    LabBinding binding;
    std::string meaning; // "spot switch, 1 when on", "cut-off in degrees", ...
};
struct LabUniformGuess {
    std::string uniform;
    std::vector<LabCandidate> candidates; // the likeliest first; empty when nothing fits
    std::string tried;                    // for one that cannot be placed: what was looked for
};

// Every uniform of the program that neither a binding nor its name fills, with its candidate meanings.
std::vector<LabUniformGuess> guessLabUniforms(const LabProgram& program, const LabBindings& bindings);

// `bindings` with each uniform's likeliest meaning from the text alone (the viewer's, which has no frames
// to try them on); `inferred` gets one line per uniform, as the grader says them.
LabBindings withTextInference(const LabProgram& program, LabBindings bindings,
                              std::vector<std::string>* inferred = nullptr);

// The vertex shader's outputs that the fragment shader reads and the vertex shader never writes.
std::vector<std::string> unwrittenVaryings(const LabProgram& program);

// The source with its comments blanked out (line breaks kept): what the reading above looks at.
std::string withoutComments(const std::string& source);

} // namespace pl
