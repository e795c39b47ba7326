#pragma once
// The shading variants (docs/interpolation.md) and the settings a frame is made with. Both renderers take
// these.
#include <glm/glm.hpp>
#include <cstdint>
#include <optional>
#include <string>

namespace pl {

enum class Interp { Smooth, Flat, NoPerspective };
enum class Lighting { Fragment, Vertex };
enum class Specular { Blinn, Phong };
enum class Precision { Float32, Float16, Float64 }; // the lighting arithmetic on the GPU
// How `noperspective` reaches the fragment stage (docs/interpolation.md): the qualifier itself, or carried by
// `smooth` as q*w and w and divided per fragment, which equals it exactly, for drivers whose clipper gets the
// qualifier wrong. Auto picks by the driver.
enum class NoPerspectivePath { Auto, Qualifier, SmoothOverW };

struct ShadingVariant {
    Interp interp = Interp::Smooth;
    Lighting lighting = Lighting::Fragment;
    Specular specular = Specular::Blinn;
    Precision precision = Precision::Float32;
};

struct FrameSettings {
    uint32_t width = 1280, height = 720;
    ShadingVariant variant;
    bool uber = false;    // the uber pipeline instead of one specialized for the scene's effects
    uint32_t msaa = 1;    // samples per pixel: 1 or 4
    bool display = false; // RGBA8 color without ids (the viewer, timing) instead of float color + ids
    // A frame read back (display false) writes and reads its triangle ids; false where nothing reads them
    // (render at a fixed exposure: exposeImage does nothing at 2^0), and its shader then leaves
    // gl_PrimitiveID out, which spares the driver assembling primitive ids (docs/bench.md, "Frames without
    // ids").
    bool ids = true;
    glm::dvec3 background{0.0};
    // --exposure (exposure.h): applied by the commands that write or show the frame, never by renderFrame.
    bool autoExposure = false;
    double exposureEv = 0.0;
    // The viewer's exposure, 2^EV: its RGBA8 display targets clamp, so the fragment shader scales them.
    // Frames read back (display false) are always drawn at 1 and exposed as they are written.
    double displayScale = 1.0;
};

const char* name(Interp v);
const char* name(Lighting v);
const char* name(Specular v);
const char* name(Precision v);
std::optional<Interp> parseInterp(const std::string& s);
std::optional<Lighting> parseLighting(const std::string& s);
std::optional<Specular> parseSpecular(const std::string& s);
std::optional<Precision> parsePrecision(const std::string& s);
const char* name(NoPerspectivePath v);
std::optional<NoPerspectivePath> parseNoPerspectivePath(const std::string& s);

// Pixel ids both renderers write beside the color: triangle index + 1, 0 for background.
constexpr uint32_t kBackgroundId = 0;
// `phonglab reference --analytic` marks the pixels of analytic sphere i with kFirstAnalyticSphereId - i: the
// true sphere, which no triangle of the mesh stands for.
constexpr uint32_t kFirstAnalyticSphereId = 0xFFFFFFFEu;

} // namespace pl
