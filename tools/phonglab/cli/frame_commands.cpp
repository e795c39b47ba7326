// render, reference, compare and explain: one frame of a scene, drawn on the device or the CPU, or taken
// apart.
#include "cli/commands.h"
#include "cli/options.h"
#include "core/output_files.h"
#include "core/error.h"
#include "core/exposure.h"
#include "core/untrusted_file.h"
#include "core/untrusted_text.h"
#include "reference/pixel_report.h"
#include "reference/reference.h"
#include "render/compare.h"
#include "render/pipelines.h"
#include "scene/load_scene.h"

#include <cstdio>
#include <filesystem>
#include <map>

namespace pl::cli {

namespace {

void writeFrameOutputs(const Args& a, const FrameSettings& settings, Image color,
                       const std::vector<uint32_t>& ids) {
    cli::writeFrameOutputs(a.positional[0], settings, std::move(color), ids, a.get("--out"), a.get("--float"),
                           a.flag("--srgb"));
}

// Each scene's output stem in DIR; two scenes that would write the same file are bad usage.
void checkDistinctNames(const std::vector<std::string>& scenes) {
    std::map<std::string, std::string> named; // output name -> the scene that took it
    for (const std::string& path : scenes) {
        std::string stem = std::filesystem::path(path).stem().string();
        if (named.count(stem))
            throw Usage("'" + path + "' and '" + named[stem] + "' would both write " + stem + ".png");
        named[stem] = path;
    }
}

// `ro` with each texture image of `scene` freed on the host once the device holds it: a big scene's peak then
// holds one copy of its textures (docs/architecture.md, "Memory").
RendererOptions releasingTextures(RendererOptions ro, Scene& scene) {
    ro.textureUploaded = [&scene](const TextureLevels& uploaded) { releaseTexture(scene, uploaded); };
    return ro;
}

// What render --out-dir knows of the run's files, so that no output is an input of the same run
// (docs/security.md): every file the scenes read (each scene read ahead when the folder lies where a scene
// may read), and the outputs written so far.
struct RunFiles {
    InputRecorder inputs;
    std::map<std::pair<uint64_t, uint64_t>, std::string> written;
};

// True when `dir` lies inside the folder some scene may read from (its own, or --asset-root).
bool scenesMayRead(const std::filesystem::path& dir, const std::vector<std::string>& scenes,
                   const LoadOptions& lo) {
    std::error_code ec;
    const std::string out = std::filesystem::weakly_canonical(dir, ec).string() + "/";
    for (const std::string& path : scenes) {
        try {
            const std::string root =
                confinementRoot(lo.assetRoot.empty() ? std::filesystem::path(path).parent_path().string()
                                                     : lo.assetRoot) +
                "/";
            if (out.rfind(root, 0) == 0) return true;
        } catch (const Error&) {
            // a scene whose folder does not exist fails on its own
        }
    }
    return false;
}

// One scene of render --out-dir: loaded, drawn and written on its own; false (its line printed) if it failed.
bool renderOneOfMany(Context& ctx, const RendererOptions& ro, const Args& a, const std::string& path,
                     const FrameSettings& settings, const LoadOptions& lo, const std::filesystem::path& dir,
                     RunFiles& run) {
    Renderer renderer;
    try {
        const std::map<std::pair<uint64_t, uint64_t>, std::string> before = run.inputs.files;
        Scene scene = loadWarned(path, lo);
        for (const auto& [id, file] : run.inputs.files)
            if (!before.count(id) && run.written.count(id))
                throw Error(path + ": reads " + file +
                            ", which this run wrote for an earlier scene; render it in "
                            "another run or choose another --out-dir");
        createRenderer(renderer, ctx, scene, releasingTextures(ro, scene));
        releaseUploaded(scene);
        GpuFrame frame = renderFrame(renderer, scene, settings);
        destroyRenderer(renderer);
        const std::string stem = (dir / std::filesystem::path(path).stem()).string();
        const std::string png = stem + ".png", pfm = a.flag("--float") ? stem + ".pfm" : "";
        for (const std::string& out : {png, pfm}) {
            std::pair<uint64_t, uint64_t> id;
            if (!out.empty() && fileIdentity(out, id) && run.inputs.files.count(id))
                throw Error(out + ": is a file a scene of this run reads" +
                            (run.inputs.files[id] == out ? "" : " (as " + run.inputs.files[id] + ")") +
                            "; --out-dir would overwrite it, choose another folder");
        }
        cli::writeFrameOutputs(path, settings, std::move(frame.color), frame.ids, png, pfm, a.flag("--srgb"));
        for (const std::string& out : {png, pfm})
            if (std::pair<uint64_t, uint64_t> id; !out.empty() && fileIdentity(out, id))
                run.written[id] = out;
        std::printf("%s.png\n", printable(stem).c_str());
        return true;
    } catch (const Error& e) {
        destroyRenderer(renderer);
        std::fprintf(stderr, "phonglab: %s\n", printable(e.what()).c_str());
    } catch (const std::bad_alloc&) {
        destroyRenderer(renderer);
        std::fprintf(stderr, "phonglab: %s: out of memory\n", printable(path).c_str());
    }
    return false;
}

// render SCENE... --out-dir DIR [--float]: one Vulkan start for many scenes; one that fails prints its one
// line and the rest go on; exit 1 at the end if any failed.
// render's frame: its ids are read only to expose the covered pixels, so that a fixed exposure of 0 EV (2^0)
// draws without them (FrameSettings::ids).
FrameSettings renderSettings(const Args& a) {
    FrameSettings settings = frameSettings(a);
    settings.ids = settings.autoExposure || settings.exposureEv != 0.0;
    return settings;
}

int renderMany(int argc, char** argv) {
    std::vector<std::string> valued, flags = kFrameFlags;
    for (const std::string& v : kFrameValued)
        if (v != "--float" && v != "--out") valued.push_back(v);
    valued.push_back("--out-dir");
    flags.push_back("--float"); // a flag here: DIR/<scene>.pfm beside each PNG
    Args a = parse(argc, argv, valued, flags);
    if (a.positional.empty()) throw Usage("--out-dir needs at least one SCENE");
    checkDistinctNames(a.positional);
    const std::filesystem::path dir = a.get("--out-dir");
    const FrameSettings settings = renderSettings(a);
    const LoadOptions lo = loadOptions(a);
    RendererOptions ro = rendererOptions(a);
    makeOutputFolder(dir.string(), "--out-dir");
    Context ctx;
    createContext(ctx, contextOptions(a));
    // The layouts, pipeline cache and pipelines, built once and shared by every scene's renderer.
    PipelineLibrary library;
    createPipelineLibrary(library, ctx, ro.pipelineCachePath, ro.noperspective);
    ro.library = &library;
    RunFiles run;
    // Into a folder a scene may read: every scene read ahead, so that no output replaces a file a later one
    // reads (a scene that fails here fails again, with its line, below).
    if (scenesMayRead(dir, a.positional, lo))
        for (const std::string& path : a.positional) {
            try {
                loadScene(path, lo);
            } catch (const Error&) {
            } catch (const std::bad_alloc&) {
            }
        }
    int failed = 0;
    for (const std::string& path : a.positional)
        failed += !renderOneOfMany(ctx, ro, a, path, settings, lo, dir, run);
    destroyPipelineLibrary(library);
    destroyContext(ctx);
    checkValidation(ctx);
    return failed ? 1 : 0;
}

// "X,Y": whole non-negative numbers, X from the left, Y from the top, as in the PNG.
bool parsePixel(const std::string& text, uint32_t& x, uint32_t& y) {
    uint64_t px = 0, py = 0;
    if (!parseNumberPair(text, ",", UINT32_MAX, px, py)) return false;
    x = uint32_t(px);
    y = uint32_t(py);
    return true;
}

} // namespace

int render(int argc, char** argv) {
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
            kFrameOptionsHelp, kDeviceOptionsHelp);
        return 0;
    }
    for (int i = 0; i < argc; ++i)
        if (std::string(argv[i]) == "--out-dir" || std::string(argv[i]).rfind("--out-dir=", 0) == 0)
            return renderMany(argc, argv);
    Phases phases;
    Args a = parse(argc, argv, kFrameValued, kFrameFlags);
    if (!a.has("--out") && !a.has("--float")) throw Usage("needs --out F.png or --float F.pfm");
    const FrameSettings settings = renderSettings(a);
    Context ctx;
    RendererOptions options = rendererOptions(a);
    PreparedRenderer prepared;
    Scene scene = loadWhileDeviceStarts(
        a, ctx, [&](const Scene& s) { prepared = prepareRenderer(s, settings, options); });
    options.prepared = &prepared;
    phases.done("load and device");
    GpuFrame frame = withRendererOn(
        ctx, scene, releasingTextures(options, scene),
        [&](Renderer& r) {
            phases.done("renderer");
            releaseUploaded(scene); // on the device now: a big scene's frame needs the memory
            GpuFrame f = renderFrame(r, scene, settings);
            phases.done("frame (pipelines, draw, readback)");
            return f;
        },
        [&] { phases.done("teardown"); });
    writeFrameOutputs(a, settings, std::move(frame.color), frame.ids);
    phases.done("write");
    std::printf("%s\n", printable(a.has("--out") ? a.get("--out") : a.get("--float")).c_str());
    return 0;
}

int reference(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab reference SCENE --float F.pfm [--out F.png] [options]\n\n"
            "Renders SCENE on the CPU in double precision: a ray through each pixel center, the nearest\n"
            "hit, and the lighting formula evaluated apart from the shaders. The oracle for tests.\n\n"
            "  --float F.pfm              the linear color, little-endian PFM\n"
            "  --out F.png                also an 8-bit PNG\n"
            "  --analytic                 intersect the true spheres named by extras.phong.analytic\n"
            "  --threads N                worker threads (default: one per core)\n%s",
            kFrameOptionsHelp);
        return 0;
    }
    std::vector<std::string> valued = kFrameValued;
    valued.push_back("--threads");
    Args a = parse(argc, argv, valued, {"--analytic", "--srgb", "--no-default-lights", "--toggle-spot"});
    if (!a.has("--out") && !a.has("--float")) throw Usage("needs --float F.pfm or --out F.png");
    FrameSettings settings = frameSettings(a);
    Scene scene = loadFor(a);
    ReferenceOptions ro;
    ro.analytic = a.flag("--analytic");
    ro.threads = unsigned(countOption(a, "--threads", 0, 1, UINT32_MAX));
    ReferenceFrame frame = renderReference(scene, settings, ro);
    writeFrameOutputs(a, settings, std::move(frame.color), frame.ids);
    std::printf("%s\n", printable(a.has("--float") ? a.get("--float") : a.get("--out")).c_str());
    return 0;
}

int compare(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::printf(
            "usage: phonglab compare SCENE --out F.png [options]\n\n"
            "Renders SCENE with the flat, smooth and noperspective qualifiers side by side, each labelled,\n"
            "and below them |flat - smooth| and |noperspective - smooth| as heat maps with their scale.\n"
            "--size is the size of one panel (default 640x360).\n%s%s",
            kFrameOptionsHelp, kDeviceOptionsHelp);
        return 0;
    }
    Args a = parse(argc, argv, kFrameValued, kFrameFlags);
    if (!a.has("--out")) throw Usage("needs --out F.png");
    if (a.has("--interp")) throw Usage("--interp does not apply: compare shows all three");
    FrameSettings settings = frameSettings(a);
    if (!a.has("--size")) settings.width = 640, settings.height = 360;
    Scene scene = loadFor(a);
    Image sheet = withRenderer(a, scene, [&](Renderer& r) { return compareSheet(r, scene, settings); });
    writePng(a.get("--out"), sheet, a.flag("--srgb"));
    std::printf("%s\n", printable(a.get("--out")).c_str());
    return 0;
}

int explain(int argc, char** argv) {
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
            kFrameOptionsHelp, kDeviceOptionsHelp);
        return 0;
    }
    std::vector<std::string> valued = kFrameValued, flags = kFrameFlags;
    valued.push_back("--pixel");
    flags.push_back("--json");
    Args a = parse(argc, argv, valued, flags);
    if (a.has("--out") || a.has("--float")) throw Usage("writes no files: --out and --float are render's");
    if (!a.has("--pixel")) throw Usage("needs --pixel X,Y");
    uint32_t x = 0, y = 0;
    if (!parsePixel(a.get("--pixel"), x, y))
        throw Usage("--pixel: '" + a.get("--pixel") + "' is not X,Y (two whole numbers, from the top left)");
    FrameSettings settings = frameSettings(a);
    if (x >= settings.width || y >= settings.height)
        throw Usage("--pixel " + a.get("--pixel") + " is outside the " + std::to_string(settings.width) +
                    "x" + std::to_string(settings.height) + " frame");
    Scene scene = loadFor(a);
    PixelReport report;
    report.scenePath = a.positional[0];
    report.settings = settings;
    report.reference = explainReferencePixel(scene, settings, x, y);
    GpuFrame frame = withRenderer(a, scene, [&](Renderer& r) { return renderFrame(r, scene, settings); });
    requireFinite(frame.color, report.scenePath);
    const double scale = exposureScale({settings.autoExposure, settings.exposureEv}, frame.color, frame.ids);
    exposeImage(frame.color, frame.ids, scale);
    const float* gpu = frame.color.at(x, y);
    report.gpu = glm::dvec3(gpu[0], gpu[1], gpu[2]);
    // The scale the frame's covered pixels get; the background keeps its color (exposeImage).
    report.exposureScale = report.reference.id != kBackgroundId ? scale : 1.0;
    // Names and paths are the scene's: JSON with its invalid UTF-8 replaced and every other character
    // outside ASCII escaped, text with its controls escaped (docs/security.md).
    const std::string out =
        a.flag("--json")
            ? explainJson(report).dump(2, ' ', true, nlohmann::json::error_handler_t::replace) + "\n"
            : printableLines(explainText(report));
    std::fwrite(out.data(), 1, out.size(), stdout);
    return 0;
}

} // namespace pl::cli
