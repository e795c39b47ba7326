// phonglab: the command line (README.md, "Using it"). Each subcommand is a function of the parsed arguments.
#include "bench.h"
#include "render/compare.h"
#include "data_paths.h"
#include "explain.h"
#include "render/effects.h"
#include "core/error.h"
#include "core/exposure.h"
#include "grade.h"
#include "core/image.h"
#include "core/output_files.h"
#include "reference/reference.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "core/untrusted_text.h"
#include "viewer.h"
#include "scene/load_scene.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace {

struct Usage : std::runtime_error {
    using std::runtime_error::runtime_error;
};

const char* kMainHelp = R"(usage: phonglab COMMAND [options]

commands:
  render SCENE --out F.png [--float F.pfm]    headless render on the chosen Vulkan device
  view [SCENE]                                the desktop viewer (default scenes/lab08.gltf)
  compare SCENE --out F.png                   flat, smooth and noperspective side by side, with differences
  reference SCENE --float F.pfm [--out F.png] the CPU reference renderer, double precision
  explain SCENE --pixel X,Y [--json]          one pixel's color taken apart in the lab's terms
  bench [SCENE...] --out DIR [--quick]       what accuracy costs in time: report.json, report.md, pareto.svg
  diff A B [--max-diff N] [--max-pixels N]    fuzzy image comparison (PNG or PFM)
  info                                        Vulkan devices, the one chosen, the features used
  grade DIR... [--out REPORT_DIR]             a lab solution's shaders against the lab's reference

Run 'phonglab COMMAND --help' for a command's options.
)";

const char* kFrameOptions = R"(  --size WxH                 output size (default 1280x720)
  --interp smooth|flat|noperspective   interpolation qualifier of the varyings (default smooth)
  --lighting fragment|vertex per-fragment (Phong) or per-vertex (Gouraud) lighting (default fragment)
  --specular blinn|phong     reflection model (default blinn)
  --camera INDEX             the INDEX-th camera node of the default scene (default 0, the first)
  --asset-root DIR           files the scene names may lie anywhere in DIR (default: the scene's folder)
  --no-default-lights        a file without lights stays unlit but for the ambient term (default: key + fill)
  --toggle-spot              start each light as the viewer's F makes it: point <-> spot (lab08: its spot)
  --pipeline specialized|uber  compile out what the scene does not use (default), or one pipeline for all
  --precision float32|float16|float64  the GPU's lighting arithmetic (default float32)
  --noperspective-path auto|qualifier|smooth-w  how noperspective reaches the fragments: the qualifier, or
                             smooth q*w and w divided per fragment (equal, and right where a driver's clipper
                             is wrong); auto (default) picks smooth-w on lavapipe; qualifier shows the driver's own
  --background R,G,B         clear color in linear RGB (default 0,0,0)
  --exposure EV|auto         scale the color by 2^EV, or by a scale from the frame itself (default 0: none)
  --srgb                     encode the PNG with the sRGB transfer function (default: none, as the lab)
)";

const char* kDeviceOptions =
    R"(  --device NAME              substring of the Vulkan device name (or PHONGLAB_DEVICE)
  --validation               Khronos validation layer on; any message it reports fails (or PHONGLAB_VALIDATION=1)
)";

struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values;
    std::map<std::string, bool> flags;
    std::vector<std::pair<std::string, std::string>> every; // each value in order, for repeatable options

    std::vector<std::string> all(const std::string& k) const {
        std::vector<std::string> out;
        for (const auto& [key, value] : every)
            if (key == k) out.push_back(value);
        return out;
    }
    bool has(const std::string& k) const { return values.count(k) > 0; }
    std::string get(const std::string& k, const std::string& fallback = "") const {
        auto it = values.find(k);
        return it == values.end() ? fallback : it->second;
    }
    bool flag(const std::string& k) const { return flags.count(k) > 0; }
};

// Options that take a value, per command; everything else starting with -- is a flag of that command.
Args parse(int argc, char** argv, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags) {
    Args a;
    for (int i = 0; i < argc; ++i) {
        std::string s = argv[i];
        if (s.rfind("--", 0) == 0) {
            std::string key = s, value;
            bool inlineValue = false;
            if (auto eq = s.find('='); eq != std::string::npos) {
                key = s.substr(0, eq);
                value = s.substr(eq + 1);
                inlineValue = true;
            }
            if (std::find(valued.begin(), valued.end(), key) != valued.end()) {
                if (!inlineValue) {
                    if (i + 1 >= argc) throw Usage(key + " needs a value");
                    value = argv[++i];
                }
                a.values[key] = value;
                a.every.push_back({key, value});
            } else if (std::find(flags.begin(), flags.end(), key) != flags.end() && !inlineValue) {
                a.flags[key] = true;
            } else {
                throw Usage("unknown option " + key);
            }
        } else {
            a.positional.push_back(s);
        }
    }
    return a;
}

bool wantsHelp(int argc, char** argv) {
    for (int i = 0; i < argc; ++i)
        if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return true;
    return false;
}

// A whole-string number option; `end` must point into a string that outlives the check (a copy, not a.get()'s
// temporary, which AddressSanitizer caught once).
double realOption(const Args& a, const std::string& key, double fallback, double min) {
    if (!a.has(key)) return fallback;
    std::string text = a.get(key);
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end || !(v >= min))
        throw Usage(key + ": '" + text + "' is not a number >= " + std::to_string(min));
    return v;
}

long long countOption(const Args& a, const std::string& key, long long fallback, long long min) {
    if (!a.has(key)) return fallback;
    std::string text = a.get(key);
    char* end = nullptr;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end || v < min)
        throw Usage(key + ": '" + text + "' is not a whole number >= " + std::to_string(min));
    return v;
}

void parseSize(const std::string& s, uint32_t& w, uint32_t& h) {
    unsigned a = 0, b = 0;
    char x = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X') || a == 0 ||
        b == 0 || a > 16384 || b > 16384)
        throw Usage("--size: '" + s + "' is not WxH with 1..16384");
    w = a;
    h = b;
}

pl::FrameSettings frameSettings(const Args& a) {
    pl::FrameSettings f;
    if (a.has("--size")) parseSize(a.get("--size"), f.width, f.height);
    if (a.has("--interp")) {
        auto v = pl::parseInterp(a.get("--interp"));
        if (!v) throw Usage("--interp: '" + a.get("--interp") + "' is not smooth, flat or noperspective");
        f.variant.interp = *v;
    }
    if (a.has("--lighting")) {
        auto v = pl::parseLighting(a.get("--lighting"));
        if (!v) throw Usage("--lighting: '" + a.get("--lighting") + "' is not fragment or vertex");
        f.variant.lighting = *v;
    }
    if (a.has("--specular")) {
        auto v = pl::parseSpecular(a.get("--specular"));
        if (!v) throw Usage("--specular: '" + a.get("--specular") + "' is not blinn or phong");
        f.variant.specular = *v;
    }
    if (a.has("--precision")) {
        auto v = pl::parsePrecision(a.get("--precision"));
        if (!v) throw Usage("--precision: '" + a.get("--precision") + "' is not float16, float32 or float64");
        f.variant.precision = *v;
    }
    if (a.has("--pipeline")) {
        std::string p = a.get("--pipeline");
        if (p != "specialized" && p != "uber")
            throw Usage("--pipeline: '" + p + "' is not specialized or uber");
        f.uber = p == "uber";
    }
    if (a.has("--exposure")) {
        auto e = pl::parseExposure(a.get("--exposure"));
        if (!e)
            throw Usage("--exposure: '" + a.get("--exposure") +
                        "' is not auto or a number of stops in [-64, 64]");
        f.autoExposure = e->automatic;
        f.exposureEv = e->ev;
    }
    if (a.has("--background")) {
        double r, g, b;
        char extra;
        if (std::sscanf(a.get("--background").c_str(), "%lf,%lf,%lf%c", &r, &g, &b, &extra) != 3)
            throw Usage("--background: '" + a.get("--background") + "' is not R,G,B");
        f.background = {r, g, b};
    }
    return f;
}

pl::LoadOptions loadOptions(const Args& a) {
    pl::LoadOptions o;
    o.cameraIndex = int(countOption(a, "--camera", -1, 0));
    o.assetRoot = a.get("--asset-root");
    o.defaultLights = !a.flag("--no-default-lights");
    o.toggleSpots = a.flag("--toggle-spot");
    return o;
}

// A scene, its warnings printed one line each.
pl::Scene loadWarned(const std::string& path, const pl::LoadOptions& options) {
    pl::Scene scene = pl::loadScene(path, options);
    for (const std::string& w : scene.warnings)
        std::fprintf(stderr, "phonglab: warning: %s\n", w.c_str());
    return scene;
}

pl::Scene loadFor(const Args& a) {
    if (a.positional.size() != 1) throw Usage("expects exactly one SCENE");
    return loadWarned(a.positional[0], loadOptions(a));
}

pl::ContextOptions contextOptions(const Args& a) {
    pl::ContextOptions o;
    o.validation = a.flag("--validation");
    o.deviceFilter = a.get("--device");
    return o;
}

pl::NoPerspectivePath noperspectivePath(const Args& a) {
    auto path = pl::parseNoPerspectivePath(a.get("--noperspective-path", "auto"));
    if (!path)
        throw Usage("--noperspective-path: '" + a.get("--noperspective-path") +
                    "' is not auto, qualifier or smooth-w");
    return *path;
}

// Runs `work` with a renderer for the scene on the chosen device, tears both down whatever happens, and fails
// when the validation layer reported anything: the headless commands' one Vulkan lifecycle.
template <class Work> auto withRenderer(const Args& a, const pl::Scene& scene, Work work) {
    pl::Context ctx;
    pl::createContext(ctx, contextOptions(a));
    pl::Renderer renderer;
    try {
        pl::RendererOptions ro;
        ro.noperspective = noperspectivePath(a);
        pl::createRenderer(renderer, ctx, scene, ro);
        auto result = work(renderer);
        pl::destroyRenderer(renderer);
        pl::destroyContext(ctx);
        pl::checkValidation(ctx);
        return result;
    } catch (...) {
        pl::destroyRenderer(renderer);
        pl::destroyContext(ctx);
        throw;
    }
}

// A frame's image outputs: checked for non-finite values, exposed (exposure.h), and all written or none
// (output_files.h). An empty path writes no such file.
void writeFrameOutputs(const std::string& scene, const pl::FrameSettings& settings, pl::Image color,
                       const std::vector<uint32_t>& ids, const std::string& png, const std::string& pfm,
                       bool srgb) {
    pl::requireFinite(color, scene);
    pl::exposeImage(color, ids, pl::exposureScale({settings.autoExposure, settings.exposureEv}, color, ids));
    std::vector<pl::OutputFile> outputs;
    if (!png.empty()) outputs.push_back({png, pl::encodePng(color, srgb)});
    if (!pfm.empty()) outputs.push_back({pfm, pl::encodePfm(color)});
    pl::writeFilesAtomically(outputs);
}

void writeFrameOutputs(const Args& a, const pl::FrameSettings& settings, pl::Image color,
                       const std::vector<uint32_t>& ids) {
    writeFrameOutputs(a.positional[0], settings, std::move(color), ids, a.get("--out"), a.get("--float"),
                      a.flag("--srgb"));
}

const std::vector<std::string> kFrameValued = {
    "--size", "--interp", "--lighting", "--specular", "--camera",    "--asset-root", "--background",
    "--out",  "--float",  "--device",   "--pipeline", "--precision", "--exposure",   "--noperspective-path"};
const std::vector<std::string> kFrameFlags = {"--validation", "--srgb", "--no-default-lights",
                                              "--toggle-spot"};

// render SCENE... --out-dir DIR [--float]: one Vulkan start for many scenes. Each scene is loaded, drawn and
// written on its own; one that fails prints its one line and the rest go on; exit 1 at the end if any failed.
int renderMany(int argc, char** argv) {
    std::vector<std::string> valued, flags = kFrameFlags;
    for (const std::string& v : kFrameValued)
        if (v != "--float" && v != "--out") valued.push_back(v);
    valued.push_back("--out-dir");
    flags.push_back("--float"); // a flag here: DIR/<scene>.pfm beside each PNG
    Args a = parse(argc, argv, valued, flags);
    if (a.positional.empty()) throw Usage("--out-dir needs at least one SCENE");
    const std::filesystem::path dir = a.get("--out-dir");
    // Made when missing, as --out makes its file; a path that is something else stays an error.
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
        throw pl::Error(dir.string() + ": --out-dir names something that is not a folder");
    std::map<std::string, std::string> named; // output name -> the scene that took it
    for (const std::string& path : a.positional) {
        std::string stem = std::filesystem::path(path).stem().string();
        if (named.count(stem))
            throw Usage("'" + path + "' and '" + named[stem] + "' would both write " + stem + ".png");
        named[stem] = path;
    }
    pl::FrameSettings settings = frameSettings(a);
    pl::LoadOptions lo = loadOptions(a);
    pl::RendererOptions ro;
    ro.noperspective = noperspectivePath(a);
    std::filesystem::create_directories(dir, ec);
    if (ec) throw pl::Error(dir.string() + ": the folder cannot be made (" + ec.message() + ")");
    pl::Context ctx;
    pl::createContext(ctx, contextOptions(a));
    // The layouts, pipeline cache and pipelines, built once and shared by every scene's renderer.
    pl::PipelineLibrary library;
    pl::createPipelineLibrary(library, ctx, ro.pipelineCachePath, ro.noperspective);
    ro.library = &library;
    int failed = 0;
    for (const std::string& path : a.positional) {
        pl::Renderer renderer;
        try {
            pl::Scene scene = loadWarned(path, lo);
            pl::createRenderer(renderer, ctx, scene, ro);
            pl::releaseUploaded(scene);
            pl::GpuFrame frame = pl::renderFrame(renderer, scene, settings);
            pl::destroyRenderer(renderer);
            const std::string stem = (dir / std::filesystem::path(path).stem()).string();
            writeFrameOutputs(path, settings, std::move(frame.color), frame.ids, stem + ".png",
                              a.flag("--float") ? stem + ".pfm" : "", a.flag("--srgb"));
            std::printf("%s.png\n", stem.c_str());
        } catch (const pl::Error& e) {
            pl::destroyRenderer(renderer);
            std::fprintf(stderr, "phonglab: %s\n", pl::printable(e.what()).c_str());
            ++failed;
        } catch (const std::bad_alloc&) {
            pl::destroyRenderer(renderer);
            std::fprintf(stderr, "phonglab: %s: out of memory\n", pl::printable(path).c_str());
            ++failed;
        }
    }
    pl::destroyPipelineLibrary(library);
    pl::destroyContext(ctx);
    pl::checkValidation(ctx);
    return failed ? 1 : 0;
}

int cmdRender(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab render SCENE --out F.png [--float F.pfm] [options]\n"
            "       phonglab render SCENE... --out-dir DIR [--float] [options]\n\n"
            "Renders SCENE headless on a Vulkan device and writes the frame. With --out-dir, renders\n"
            "every SCENE in one process (one Vulkan start) into DIR/<scene name>.png (and .pfm with\n"
            "--float); a scene that fails prints its error and the others are still written; the exit\n"
            "status is 1 if any failed.\n\n"
            "  --out F.png                8-bit RGBA, round(clamp(c,0,1)*255)\n"
            "  --float F.pfm              the unclamped linear color, little-endian PFM\n"
            "  --out-dir DIR              many scenes, one file each, named after the scene\n%s%s",
            kFrameOptions, kDeviceOptions);
        return 0;
    }
    for (int i = 0; i < argc; ++i)
        if (std::string(argv[i]) == "--out-dir" || std::string(argv[i]).rfind("--out-dir=", 0) == 0)
            return renderMany(argc, argv);
    Args a = parse(argc, argv, kFrameValued, kFrameFlags);
    if (!a.has("--out") && !a.has("--float")) throw Usage("needs --out F.png or --float F.pfm");
    pl::FrameSettings settings = frameSettings(a);
    pl::Scene scene = loadFor(a);

    pl::GpuFrame frame = withRenderer(a, scene, [&](pl::Renderer& r) {
        pl::releaseUploaded(scene); // on the device now: a big scene's frame needs the memory
        return pl::renderFrame(r, scene, settings);
    });

    writeFrameOutputs(a, settings, std::move(frame.color), frame.ids);
    std::printf("%s\n", a.has("--out") ? a.get("--out").c_str() : a.get("--float").c_str());
    return 0;
}

int cmdReference(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab reference SCENE --float F.pfm [--out F.png] [options]\n\n"
            "Renders SCENE on the CPU in double precision: a ray through each pixel center, the nearest\n"
            "hit, and the lighting formula evaluated apart from the shaders. The oracle for tests.\n\n"
            "  --float F.pfm              the linear color, little-endian PFM\n"
            "  --out F.png                also an 8-bit PNG\n"
            "  --analytic                 intersect the true spheres named by extras.phong.analytic\n"
            "  --threads N                worker threads (default: one per core)\n%s",
            kFrameOptions);
        return 0;
    }
    std::vector<std::string> valued = kFrameValued;
    valued.push_back("--threads");
    Args a = parse(argc, argv, valued, {"--analytic", "--srgb", "--no-default-lights", "--toggle-spot"});
    if (!a.has("--out") && !a.has("--float")) throw Usage("needs --float F.pfm or --out F.png");
    pl::FrameSettings settings = frameSettings(a);
    pl::Scene scene = loadFor(a);
    pl::ReferenceOptions ro;
    ro.analytic = a.flag("--analytic");
    ro.threads = unsigned(countOption(a, "--threads", 0, 1));
    pl::ReferenceFrame frame = pl::renderReference(scene, settings, ro);
    writeFrameOutputs(a, settings, std::move(frame.color), frame.ids);
    std::printf("%s\n", a.has("--float") ? a.get("--float").c_str() : a.get("--out").c_str());
    return 0;
}

// "X,Y": whole non-negative numbers, X from the left, Y from the top, as in the PNG.
bool parsePixel(const std::string& text, uint32_t& x, uint32_t& y) {
    unsigned long long px = 0, py = 0;
    int used = 0;
    if (std::sscanf(text.c_str(), "%llu,%llu%n", &px, &py, &used) != 2 || size_t(used) != text.size() ||
        text[0] == '-' || text.find(",-") != std::string::npos || px > UINT32_MAX || py > UINT32_MAX)
        return false;
    x = uint32_t(px);
    y = uint32_t(py);
    return true;
}

int cmdExplain(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab explain SCENE --pixel X,Y [--json] [options]\n\n"
            "Takes the color of one pixel apart in the lab's terms (docs/lighting.md, \"Explaining a\n"
            "pixel\"): the surface the ray through its center hits, the emissive and ambient terms, and per\n"
            "light N.L, lum, N.H (or R.V), the attenuation, the spot's cone test and falloff, its diffuse "
            "and\n"
            "specular; then the reference's value, the GPU's (the float frame render --float writes) and\n"
            "their difference. For flat, noperspective and per-vertex variants, also what smooth would have\n"
            "interpolated there.\n\n"
            "  --pixel X,Y                X from the left, Y from the top, as in the PNG\n"
            "  --json                     one JSON object instead of the text\n%s%s",
            kFrameOptions, kDeviceOptions);
        return 0;
    }
    std::vector<std::string> valued = kFrameValued;
    valued.push_back("--pixel");
    std::vector<std::string> flags = kFrameFlags;
    flags.push_back("--json");
    Args a = parse(argc, argv, valued, flags);
    if (a.has("--out") || a.has("--float")) throw Usage("writes no files: --out and --float are render's");
    if (!a.has("--pixel")) throw Usage("needs --pixel X,Y");
    uint32_t x = 0, y = 0;
    if (!parsePixel(a.get("--pixel"), x, y))
        throw Usage("--pixel: '" + a.get("--pixel") + "' is not X,Y (two whole numbers, from the top left)");
    pl::FrameSettings settings = frameSettings(a);
    if (x >= settings.width || y >= settings.height)
        throw Usage("--pixel " + a.get("--pixel") + " is outside the " + std::to_string(settings.width) +
                    "x" + std::to_string(settings.height) + " frame");
    pl::Scene scene = loadFor(a);
    pl::PixelReport report;
    report.scenePath = a.positional[0];
    report.settings = settings;
    report.reference = pl::explainReferencePixel(scene, settings, x, y);
    pl::GpuFrame frame =
        withRenderer(a, scene, [&](pl::Renderer& r) { return pl::renderFrame(r, scene, settings); });
    pl::requireFinite(frame.color, report.scenePath);
    const double scale =
        pl::exposureScale({settings.autoExposure, settings.exposureEv}, frame.color, frame.ids);
    pl::exposeImage(frame.color, frame.ids, scale);
    const float* gpu = frame.color.at(x, y);
    report.gpu = glm::dvec3(gpu[0], gpu[1], gpu[2]);
    // The scale the frame's covered pixels get; the background keeps its color (exposeImage).
    report.exposureScale = report.reference.id != pl::kBackgroundId ? scale : 1.0;
    if (a.flag("--json"))
        std::printf("%s\n", pl::explainJson(report).dump(2).c_str());
    else
        std::printf("%s", pl::explainText(report).c_str());
    return 0;
}

int cmdDiff(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab diff A B [--max-diff N] [--max-pixels N]\n\n"
            "Compares two images of the same size (PNG or PFM, mixed allowed). A pixel differs when any\n"
            "channel differs by more than --max-diff; the command fails (exit 1) when more than\n"
            "--max-pixels pixels differ.\n\n"
            "  --max-diff N    per-channel limit: 8-bit steps (0..255) when both are PNG, else linear\n"
            "                  float (default 0)\n"
            "  --max-pixels N  how many pixels may differ (default 0)\n");
        return 0;
    }
    Args a = parse(argc, argv, {"--max-diff", "--max-pixels"}, {});
    if (a.positional.size() != 2) throw Usage("expects two images A and B");
    pl::Image x = pl::readImage(a.positional[0]), y = pl::readImage(a.positional[1]);
    if (x.width != y.width || x.height != y.height)
        throw pl::Error(a.positional[1] + ": size " + std::to_string(y.width) + "x" +
                        std::to_string(y.height) + " differs from " + a.positional[0] + "'s " +
                        std::to_string(x.width) + "x" + std::to_string(x.height));
    bool eightBit = !pl::isPfm(a.positional[0]) && !pl::isPfm(a.positional[1]);
    double maxDiff = realOption(a, "--max-diff", 0.0, 0.0);
    long long maxPixels = countOption(a, "--max-pixels", 0, 0);
    // In 8-bit mode the limit is in steps; half a step of slack absorbs the /255 rounding of the decode.
    double limit = eightBit ? (maxDiff + 0.5) / 255.0 : maxDiff;
    pl::DiffStats s = pl::diffImages(x, y, limit);
    std::printf("%zu of %zu pixels differ by more than %g%s; max %g%s, mean %g, PSNR %.2f dB\n", s.over,
                s.compared, maxDiff, eightBit ? " steps" : "", eightBit ? s.maxAbs * 255.0 : s.maxAbs,
                eightBit ? " steps" : "", s.meanAbs, s.psnr);
    if ((long long)s.over > maxPixels) {
        std::fprintf(stderr, "phonglab: %s and %s differ: %zu pixels over the limit (at most %lld allowed)\n",
                     a.positional[0].c_str(), a.positional[1].c_str(), s.over, maxPixels);
        return 1;
    }
    return 0;
}

int cmdInfo(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab info [SCENE] [--device NAME] [--validation] [--noperspective-path P]\n\n"
            "Lists the Vulkan devices, the one phonglab chooses, and the features it uses; with SCENE,\n"
            "also the scene's effect set: what its specialized pipelines evaluate.\n");
        return 0;
    }
    Args a = parse(argc, argv, {"--device", "--noperspective-path"}, {"--validation"});
    if (a.positional.size() > 1) throw Usage("takes at most one SCENE");
    if (a.positional.size() == 1) {
        pl::Scene scene = loadFor(a);
        std::printf("scene %s: %zu triangles, %zu materials\n", a.positional[0].c_str(),
                    scene.triangleCount(), scene.materials.size() - 1);
        std::printf("camera: %s\n",
                    scene.hasCamera ? "the file's" : "the framing camera (the file has none)");
        std::printf("lights:%s\n", scene.defaultLights ? " phonglab's default rig (the file has none)" : "");
        for (const pl::Light& l : scene.lights)
            std::printf("  %s: %s\n", l.name.c_str(),
                        l.type == pl::LightType::Point  ? "point"
                        : l.type == pl::LightType::Spot ? "spot"
                                                        : "directional");
        std::printf("effects:\n%s", pl::describe(pl::effectsOf(scene)).c_str());
    }
    std::printf("devices:\n");
    for (const pl::DeviceInfo& d : pl::listDevices())
        std::printf("  %s (%s, Vulkan %u.%u.%u, %s)\n", d.name.c_str(), pl::deviceTypeName(d.type),
                    VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion),
                    VK_API_VERSION_PATCH(d.apiVersion), d.driver.c_str());
    pl::Context ctx;
    pl::createContext(ctx, contextOptions(a));
    std::printf("chosen: %s (%s)\n", ctx.properties.deviceName, ctx.driverName.c_str());
    std::printf("validation: %s\n", ctx.validation ? "on" : "off");
    std::printf("noperspective: %s\n",
                pl::noperspectiveBySmooth(ctx, noperspectivePath(a))
                    ? "carried by smooth as q*w and w, divided per fragment (this driver's clipper gets the "
                      "qualifier wrong; --noperspective-path qualifier shows it)"
                    : "the qualifier itself");
    std::printf("features used:");
    for (const std::string& f : ctx.featuresUsed)
        std::printf(" %s;", f.c_str());
    std::printf("\nmax lights: %d, lighting uniform block: %zu bytes (device limit %u)\n", PL_MAX_LIGHTS,
                sizeof(pl::gpu::LightData) * PL_MAX_LIGHTS, ctx.properties.limits.maxUniformBufferRange);
    if (const char* threads = std::getenv("LP_NUM_THREADS")) std::printf("LP_NUM_THREADS: %s\n", threads);
    pl::destroyContext(ctx);
    pl::checkValidation(ctx);
    return 0;
}

int cmdCompare(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab compare SCENE --out F.png [options]\n\n"
            "Renders SCENE with the flat, smooth and noperspective qualifiers side by side, each labelled,\n"
            "and below them |flat - smooth| and |noperspective - smooth| as heat maps with their scale.\n"
            "--size is the size of one panel (default 640x360).\n%s%s",
            kFrameOptions, kDeviceOptions);
        return 0;
    }
    Args a = parse(argc, argv, kFrameValued, kFrameFlags);
    if (!a.has("--out")) throw Usage("needs --out F.png");
    if (a.has("--interp")) throw Usage("--interp does not apply: compare shows all three");
    pl::FrameSettings settings = frameSettings(a);
    if (!a.has("--size")) settings.width = 640, settings.height = 360;
    pl::Scene scene = loadFor(a);
    pl::Image sheet =
        withRenderer(a, scene, [&](pl::Renderer& r) { return pl::compareSheet(r, scene, settings); });
    pl::writePng(a.get("--out"), sheet, a.flag("--srgb"));
    std::printf("%s\n", a.get("--out").c_str());
    return 0;
}

int cmdBench(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab bench [SCENE...] --out DIR [--quick] [--size WxH] [--frames N] [--warmup N]\n\n"
            "For each scene (default: lab08, multilight, interpolation; with --quick the interpolation scene "
            "alone)\n"
            "and each variant along the accuracy axes (interpolation, vertex/fragment lighting, "
            "specialized/uber\n"
            "pipeline, float16/32/64 precision, 1x/4x MSAA, sphere tessellation where the scene has analytic "
            "spheres)\n"
            "it times frames on the device (GPU time from timestamps, CPU time, fragment invocations) and "
            "measures\n"
            "the error against the reference; then time against light count and resolution, and lab08's "
            "draw\n"
            "against phonglab-raw, the minimal Vulkan program (1920x1080; --quick 640x360). Writes "
            "DIR/report.json,\n"
            "DIR/report.md and DIR/pareto.svg.\n\n"
            "  --quick          one scene, fewer levels and frames: a few seconds on two cores\n"
            "  --size WxH       frame size (default 640x360; --quick 320x180)\n"
            "  --frames N       timed frames per variant after the warm-up (default 30; --quick 10)\n"
            "  --warmup N       frames before timing (default 5; --quick 2)\n"
            "  --replot DIR     redraw DIR/pareto.svg from DIR/report.json without measuring\n"
            "  --pipeline specialized|uber  the pipeline of every axis but the pipeline axis (default "
            "specialized)\n%s",
            kDeviceOptions);
        return 0;
    }
    Args a =
        parse(argc, argv, {"--out", "--size", "--frames", "--warmup", "--device", "--replot", "--pipeline"},
              {"--quick", "--validation"});
    if (a.has("--replot")) return pl::replotBench(a.get("--replot"));
    if (!a.has("--out")) throw Usage("needs --out DIR");
    pl::BenchOptions o;
    o.quick = a.flag("--quick");
    if (o.quick) o.width = 320, o.height = 180, o.frames = 10, o.warmup = 2;
    if (a.has("--size")) parseSize(a.get("--size"), o.width, o.height);
    o.frames = int(countOption(a, "--frames", o.frames, 1));
    o.warmup = int(countOption(a, "--warmup", o.warmup, 0));
    o.uber = frameSettings(a).uber;
    o.scenes = a.positional;
    o.sceneDir = std::filesystem::exists("scenes/lab08.gltf") ? "scenes" : pl::dataPath("scenes");
    o.outDir = a.get("--out");
    o.rawExe = (std::filesystem::canonical("/proc/self/exe").parent_path() / "phonglab-raw").string();
    o.context = contextOptions(a);
    return pl::runBench(o);
}

// --uniform NAME=QUANTITY, repeated, over the framework's names.
pl::LabBindings labBindings(const Args& a) {
    pl::LabBindings bindings = pl::frameworkBindings();
    for (const std::string& mapping : a.all("--uniform")) {
        std::string problem;
        if (!pl::addLabBinding(bindings, mapping, problem)) throw Usage("--uniform " + problem);
    }
    return bindings;
}

int cmdView(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab view [SCENE] [options]\n\n"
            "Opens SCENE (default scenes/lab08.gltf) in a window. Keys: F spot on/off, arrows aim the spot,\n"
            "=/- widen/narrow its cut-off, Tab next light, W A S D Q E move the light (right mouse button\n"
            "held: fly the camera, mouse look), left drag orbit the scene, wheel zoom, Home frame the "
            "scene,\n"
            "End the file's camera, [ ] exposure -/+ half a stop, 1 2 3 flat/smooth/noperspective, C the\n"
            "three side by side, G per-vertex/per-fragment lighting, B Blinn/Phong, F5 reload shaders,\n"
            "F12 screenshot, H overlay, Esc quit.\n\n"
            "  --size WxH                 window size (default 1280x720)\n"
            "  --no-vsync                 present without waiting for vertical blank\n"
            "  --frames N                 quit after N frames\n"
            "  --screenshot F.png         with --frames: write the last frame's image\n"
            "  --screenshot-dir DIR       where F12 writes phonglab-NNNN.png (default .)\n"
            "  --shaders DIR              GLSL that F5 recompiles (default: the source tree's shaders/)\n"
            "  --lab-shaders DIR          draw with a lab solution's VertexShader.glsl and "
            "FragmentShader.glsl\n"
            "                             (the lab framework's style; F5 reloads them; docs/lab-shaders.md)\n"
            "  --uniform NAME=QUANTITY    with --lab-shaders: fill uniform NAME with QUANTITY (repeatable;\n"
            "                             phonglab grade --help lists them)\n"
            "  --no-light-lists           every object loops over every light (for benchmarks)\n"
            "  --exposure EV|auto         the start exposure (auto: from the first frame, as render's)\n"
            "  --interp, --lighting, --specular, --camera, --no-default-lights, --toggle-spot,\n"
            "  --noperspective-path as for render\n%s",
            kDeviceOptions);
        return 0;
    }
    Args a =
        parse(argc, argv,
              {"--size", "--interp", "--lighting", "--specular", "--camera", "--asset-root", "--device",
               "--frames", "--screenshot", "--screenshot-dir", "--shaders", "--pipeline", "--exposure",
               "--noperspective-path", "--lab-shaders", "--uniform"},
              {"--validation", "--no-vsync", "--no-light-lists", "--no-default-lights", "--toggle-spot"});
    pl::ViewerOptions o;
    pl::FrameSettings f = frameSettings(a);
    o.variant = f.variant;
    o.exposure = {f.autoExposure, f.exposureEv};
    o.noperspective = noperspectivePath(a);
    o.uber = f.uber;
    o.lightLists = !a.flag("--no-light-lists");
    if (a.has("--size")) o.width = f.width, o.height = f.height;
    if (a.positional.size() > 1) throw Usage("expects at most one SCENE");
    o.scenePath = a.positional.empty() ? "scenes/lab08.gltf" : a.positional[0];
    if (a.positional.empty() && !std::filesystem::exists(o.scenePath)) // started outside the source tree
        o.scenePath = pl::dataPath("scenes/lab08.gltf");
    o.load = loadOptions(a);
    o.vsync = !a.flag("--no-vsync");
    o.frames = int(countOption(a, "--frames", 0, 1));
    o.screenshot = a.get("--screenshot");
    o.screenshotDir = a.get("--screenshot-dir", ".");
    o.shaderDir = a.get("--shaders", pl::dataPath("shaders"));
    o.labShaderDir = a.get("--lab-shaders");
    if (a.has("--uniform") && o.labShaderDir.empty()) throw Usage("--uniform needs --lab-shaders");
    o.labBindings = labBindings(a);
    o.context = contextOptions(a);
    return pl::runViewer(o);
}

std::string quantityHelp() {
    std::string text;
    for (const pl::LabQuantityInfo& q : pl::labQuantities())
        text += "    " + std::string(q.name) +
                std::string(20 - std::min<size_t>(19, std::strlen(q.name)), ' ') + q.what + "\n";
    return text;
}

int cmdGrade(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab grade DIR... [options]\n\n"
            "Grades lab solutions: each DIR holds VertexShader.glsl and FragmentShader.glsl in the lab\n"
            "framework's style (#version 330, loose uniforms). Renders the lab's states (point light, spot "
            "on,\n"
            "spot rotated, cut-off widened and narrowed, and diagnostic ones) with the solution and with "
            "the\n"
            "lab's reference; one PASS/FAIL line per state with the likeliest cause of a failure. With "
            "several\n"
            "DIRs: one line per folder and a summary. Exit 0 when all pass, 1 otherwise, 2 on bad usage.\n"
            "(docs/lab-shaders.md)\n\n"
            "  --scene SCENE              the scene (default scenes/lab08.gltf); its first point or spot "
            "light\n"
            "                             is the lab's (without one: phonglab's default key light)\n"
            "  --uniform NAME=QUANTITY    fill the solution's uniform NAME with QUANTITY (repeatable); the\n"
            "                             framework's names (Model, View, Projection, light_position, ...)\n"
            "                             are filled without it; DIR/phonglab-uniforms.txt may hold the\n"
            "                             same NAME=QUANTITY lines, one per line. Quantities:\n%s"
            "  --out REPORT_DIR           write report.md and, per state, the solution's frame, the "
            "reference\n"
            "                             and a heat map of the difference\n"
            "  --size WxH                 frame size (default 320x240)\n"
            "  --timeout SECONDS          a folder whose shaders take longer to compile fails alone; a "
            "frame\n"
            "                             that takes longer to draw (an endless loop) ends the run, exit 1\n"
            "                             (default 30)\n"
            "  --camera, --asset-root     as for render\n%s",
            quantityHelp().c_str(), kDeviceOptions);
        return 0;
    }
    Args a = parse(
        argc, argv,
        {"--scene", "--uniform", "--out", "--size", "--camera", "--asset-root", "--device", "--timeout"},
        {"--validation"});
    pl::GradeOptions o;
    if (a.positional.empty()) throw Usage("expects at least one lab solution folder");
    o.dirs = a.positional;
    o.bindings = labBindings(a);
    o.scenePath = a.get("--scene", "scenes/lab08.gltf");
    if (!a.has("--scene") && !std::filesystem::exists(o.scenePath)) // started outside the source tree
        o.scenePath = pl::dataPath("scenes/lab08.gltf");
    if (a.has("--size")) parseSize(a.get("--size"), o.width, o.height);
    o.load = loadOptions(a);
    o.load.defaultLights = true;
    o.reportDir = a.get("--out");
    o.frameTimeoutSeconds = realOption(a, "--timeout", 30, 0.001);
    if (o.frameTimeoutSeconds > 1e6) throw Usage("--timeout: at most 1000000 seconds");
    o.context = contextOptions(a);
    return pl::runGrade(o);
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
        !std::strcmp(argv[1], "help")) {
        std::printf("%s", kMainHelp);
        return argc < 2 ? 2 : 0;
    }
    static const std::map<std::string, int (*)(int, char**)> commands = {
        {"render", cmdRender},   {"reference", cmdReference}, {"diff", cmdDiff},
        {"info", cmdInfo},       {"compare", cmdCompare},     {"view", cmdView},
        {"explain", cmdExplain}, {"bench", cmdBench},         {"grade", cmdGrade},
    };
    std::string command = argv[1];
    auto it = commands.find(command);
    if (it == commands.end()) {
        std::fprintf(stderr, "phonglab: unknown command '%s' (see phonglab --help)\n", command.c_str());
        return 2;
    }
    try {
        return it->second(argc - 2, argv + 2);
    } catch (const Usage& e) {
        std::fprintf(stderr, "phonglab: %s: %s (see phonglab %s --help)\n", command.c_str(),
                     pl::printable(e.what()).c_str(), command.c_str());
        return 2;
    } catch (const pl::Error& e) {
        std::fprintf(stderr, "phonglab: %s\n", pl::printable(e.what()).c_str());
        return 1;
    } catch (const std::bad_alloc&) {
        // Every size a file declares is checked before it is allocated; this is the machine's own limit.
        std::fprintf(stderr, "phonglab: %s: out of memory\n", command.c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "phonglab: %s: internal error (%s)\n", command.c_str(), e.what());
        return 1;
    }
}
