#pragma once
// Where a student's lab 08 shaders are in what the student handed in (docs/lab-shaders.md, "Folders as
// students hand them in"): the folder itself, or the framework's tree around it, gfx-framework's
// src/lab_m1/lab8/shaders/ or the older EGC-Framework's Source/Laboratoare/Laborator8/Shaders/.
#include <string>

namespace pl {

struct LabSubmission {
    std::string dir;     // as given
    std::string shaders; // the folder that holds the two files (dir itself when they are there)
    bool bonus = false;  // a FragmentShaderBonus.glsl beside them
};

// Looks in `dir`, then in the two frameworks' layouts, then (bounded, links not followed) for the one folder
// under it whose path names lab 8 and that holds VertexShader.glsl. Without one, `shaders` is `dir`, whose
// compile then says what is missing.
LabSubmission findLabShaders(const std::string& dir);

} // namespace pl
