// phonglab bench: what accuracy costs in time (docs/bench.md). For each scene and each variant along the
// accuracy axes it times frames on the device (timestamp queries, pipeline statistics) and measures the error
// against the CPU reference, then writes report.json, report.md and pareto.svg.
#include "commands/bench/bench.h"
#include "support/data_paths.h"
#include "commands/bench/bench_plot.h"

#include "core/error.h"
#include "core/output_files.h"
#include "core/untrusted_file.h"
#include "core/untrusted_text.h"
#include "reference/reference.h"
#include "render/renderer.h"
#include "vulkan/gpu_timer.h"
#include "scene/load_scene.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cmath>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <cstring>
#include <sstream>
#include <thread>

namespace pl {
namespace {

using nlohmann::json;

struct Case {
    std::string scene, axis, variant;
    FrameSettings settings;
    uint32_t tessellation = 0;          // segments of the analytic spheres' meshes; 0: as in the file
    bool supersampledReference = false; // MSAA axis: against 4x4 rays per pixel
    std::optional<Filtering> filtering; // texture-filtering axis: every texture's sampler replaced
};

struct Measured {
    std::vector<double> gpuMs, cpuMs;
    uint64_t fragments = 0;
    GpuFrame frame;
};

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    double pos = p * double(v.size() - 1);
    size_t i = size_t(pos);
    double f = pos - double(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// Renders `frames` frames after `warmup`, recording each anew as an application would, and waits for each so
// the timestamps belong to one frame.
Measured measure(Renderer& r, const Scene& scene, const FrameSettings& settings, int warmup, int frames) {
    Context& ctx = *r.ctx;
    Effects effects = effectsOf(r, scene);
    updateUniforms(r, scene, effects, scene.camera, settings);
    FrameSettings display = settings;
    display.display = true; // timed as a window shows it: RGBA8, no ids
    VkPipeline displayPipeline = pipelineFor(r, pipelineKey(display, effects, settings.variant.interp));
    RenderTargets t = createTargets(ctx, display);
    GpuTimer timer = createGpuTimer(ctx, 2);
    VkQueryPool statistics = VK_NULL_HANDLE;
    if (ctx.pipelineStatistics) {
        VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        q.queryType = VK_QUERY_TYPE_PIPELINE_STATISTICS;
        q.queryCount = 1;
        q.pipelineStatistics = VK_QUERY_PIPELINE_STATISTIC_FRAGMENT_SHADER_INVOCATIONS_BIT;
        PL_VK(vkCreateQueryPool(ctx.device, &q, nullptr, &statistics));
    }
    CommandSlot slot = createCommandSlot(ctx);
    const VkCommandBuffer cmd = slot.cmd;

    Measured m;
    std::vector<double> intervals;
    for (int i = 0; i < warmup + frames; ++i) {
        auto cpuStart = std::chrono::steady_clock::now();
        beginCommands(slot);
        resetGpuTimer(cmd, timer);
        if (statistics) vkCmdResetQueryPool(cmd, statistics, 0, 1);
        markGpuTime(cmd, timer, 0, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT);
        if (statistics) vkCmdBeginQuery(cmd, statistics, 0, 0);
        recordScene(r, cmd, t, display, displayPipeline);
        if (statistics) vkCmdEndQuery(cmd, statistics, 0);
        markGpuTime(cmd, timer, 1, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT);
        submitCommands(ctx, slot);
        double cpu =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpuStart).count();
        PL_VK(vkWaitForFences(ctx.device, 1, &slot.fence, VK_TRUE, UINT64_MAX));
        PL_VK(vkResetFences(ctx.device, 1, &slot.fence));
        if (i < warmup) continue;
        readGpuTimer(ctx, timer, true, intervals);
        m.gpuMs.push_back(intervals[0]);
        m.cpuMs.push_back(cpu);
        if (statistics)
            PL_VK(vkGetQueryPoolResults(ctx.device, statistics, 0, 1, sizeof m.fragments, &m.fragments,
                                        sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    }
    destroyCommandSlot(ctx, slot);
    destroyGpuTimer(ctx, timer);
    if (statistics) vkDestroyQueryPool(ctx.device, statistics, nullptr);
    destroyTargets(ctx, t);
    m.frame =
        renderFrame(r, scene, settings); // the analysis frame (float color, ids) the error is measured on
    return m;
}

// What every case is measured against: the formula evaluated exactly — per fragment, perspective-correct, in
// double, on the true spheres where the scene names them — one ray per pixel, or 4x4 rays per pixel
// box-filtered for the MSAA axis (what an antialiased image converges to). Only the specular model follows
// the case.
struct Truth {
    Image color;
    std::vector<uint8_t> covered; // per pixel: some ray of the pixel hits the scene
};

Truth truthFor(const Scene& original, const Case& c) {
    ReferenceOptions ro;
    ro.analytic = !original.spheres.empty();
    FrameSettings ideal;
    ideal.width = c.settings.width;
    ideal.height = c.settings.height;
    ideal.variant.specular = c.settings.variant.specular;
    if (!c.supersampledReference) {
        ReferenceFrame f = renderReference(original, ideal, ro);
        Truth t{std::move(f.color), std::vector<uint8_t>(f.ids.size())};
        for (size_t i = 0; i < f.ids.size(); ++i)
            t.covered[i] = f.ids[i] != kBackgroundId;
        return t;
    }
    FrameSettings big = ideal;
    big.width *= 4;
    big.height *= 4;
    ReferenceFrame fine = renderReference(original, big, ro);
    Truth t{Image(ideal.width, ideal.height), std::vector<uint8_t>(size_t(ideal.width) * ideal.height)};
    for (uint32_t y = 0; y < ideal.height; ++y)
        for (uint32_t x = 0; x < ideal.width; ++x) {
            double sum[3] = {};
            bool covered = false;
            for (uint32_t j = 0; j < 4; ++j)
                for (uint32_t i = 0; i < 4; ++i) {
                    const float* ray = fine.color.at(x * 4 + i, y * 4 + j);
                    for (int k = 0; k < 3; ++k)
                        sum[k] += ray[k];
                    covered |= fine.ids[size_t(y * 4 + j) * big.width + x * 4 + i] != kBackgroundId;
                }
            for (int k = 0; k < 3; ++k)
                t.color.at(x, y)[k] = float(sum[k] / 16);
            t.covered[size_t(y) * ideal.width + x] = covered;
        }
    return t;
}

json errorOf(const GpuFrame& gpu, const Truth& truth) {
    // Covered pixels: those the GPU or the exact image covers, so that a silhouette counts where the mesh
    // spills over the true surface and where it falls short of it (an inscribed tessellation only falls
    // short). Non-finite GPU pixels (lavapipe's noperspective clipping defect, docs/interpolation.md) are
    // counted apart.
    std::vector<uint8_t> mask(gpu.ids.size());
    size_t nonFinite = 0;
    for (size_t i = 0; i < mask.size(); ++i) {
        bool finite = std::isfinite(gpu.color.rgb[i * 3]) && std::isfinite(gpu.color.rgb[i * 3 + 1]) &&
                      std::isfinite(gpu.color.rgb[i * 3 + 2]);
        nonFinite += !finite;
        mask[i] = (gpu.ids[i] != kBackgroundId || truth.covered[i]) && finite;
    }
    DiffStats s = diffImages(gpu.color, truth.color, 1.0 / 255.0, &mask);
    return {{"mean_abs", s.meanAbs},
            {"max_abs", s.maxAbs},
            {"psnr_db", std::isfinite(s.psnr) ? s.psnr : 999.0},
            {"share_over_1_255", s.shareOver255},
            {"pixels", s.compared},
            {"nonfinite_pixels", nonFinite}};
}

std::vector<Case> casesFor(const std::string& path, const Scene& scene, const BenchOptions& o) {
    std::vector<Case> cases;
    std::string sceneName = std::filesystem::path(path).stem().string();
    auto add = [&](const std::string& axis, const std::string& variant, auto tweak) {
        Case c;
        c.scene = sceneName;
        c.axis = axis;
        c.variant = variant;
        c.settings.width = o.width;
        c.settings.height = o.height;
        c.settings.uber = o.uber;
        tweak(c);
        cases.push_back(c);
    };
    for (Interp i : {Interp::Flat, Interp::Smooth, Interp::NoPerspective})
        add("interpolation", name(i), [&](Case& c) { c.settings.variant.interp = i; });
    add("lighting", "vertex", [](Case& c) { c.settings.variant.lighting = Lighting::Vertex; });
    add("lighting", "fragment", [](Case&) {});
    add("pipeline", "specialized", [](Case& c) { c.settings.uber = false; });
    add("pipeline", "uber", [](Case& c) { c.settings.uber = true; });
    for (Precision p : {Precision::Float16, Precision::Float32, Precision::Float64})
        add("precision", name(p), [&](Case& c) { c.settings.variant.precision = p; });
    add("msaa", "1x", [](Case& c) { c.supersampledReference = true; });
    add("msaa", "4x", [](Case& c) {
        c.settings.msaa = 4;
        c.supersampledReference = true;
    });
    if (!scene.textures.empty()) {
        // Filtering trades aliasing for time; measured against the supersampled truth, which averages the
        // texture over each pixel with the file's own samplers at 4x4 rays.
        const std::pair<Filtering, const char*> filters[] = {{Filtering::Nearest, "nearest"},
                                                             {Filtering::Bilinear, "bilinear"},
                                                             {Filtering::Trilinear, "trilinear"},
                                                             {Filtering::Anisotropic, "anisotropic 16x"}};
        for (auto [f, label] : filters)
            add("filtering", label, [&](Case& c) {
                c.filtering = f;
                c.supersampledReference = true;
            });
    }
    if (!scene.spheres.empty()) {
        std::vector<uint32_t> levels =
            o.quick ? std::vector<uint32_t>{8, 32, 128} : std::vector<uint32_t>{8, 16, 32, 64, 128, 256};
        for (uint32_t n : levels)
            add("tessellation", std::to_string(n) + " segments", [&](Case& c) { c.tessellation = n; });
    }
    return cases;
}

// Least-squares line y = a + b x, and R^2.
json fit(const std::vector<double>& x, const std::vector<double>& y) {
    double n = double(x.size()), sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < x.size(); ++i)
        sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    double b = (n * sxy - sx * sy) / std::max(1e-30, n * sxx - sx * sx), a = (sy - b * sx) / n;
    double ssr = 0, sst = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        ssr += std::pow(y[i] - (a + b * x[i]), 2);
        sst += std::pow(y[i] - sy / n, 2);
    }
    return {{"intercept_ms", a}, {"slope_ms", b}, {"r2", sst > 0 ? 1 - ssr / sst : 1.0}};
}

// The outputs of a run, written together and atomically (core/output_files.h): a full disk or a failure
// leaves the previous files, never a .partial.
void writeOutputs(const std::vector<std::pair<std::filesystem::path, std::string>>& files) {
    std::vector<OutputFile> outputs;
    for (const auto& [path, text] : files)
        outputs.push_back({path.string(), std::vector<unsigned char>(text.begin(), text.end())});
    writeFilesAtomically(outputs);
}

// The members --replot reads, each checked before it is read: a report that lacks one, or holds another type
// there, is one line naming it.
void checkReplotInput(const std::string& file, const json& report) {
    auto need = [&](bool ok, const std::string& element, const char* problem) {
        if (!ok) throw Error(file + ": " + element + ": " + problem + "; not a bench report");
    };
    need(report.is_object(), "the top level", "is not an object");
    need(report.contains("cases") && report["cases"].is_array(), "cases", "is not an array");
    need(report.contains("device") && report["device"].is_object() && report["device"].contains("name") &&
             report["device"]["name"].is_string(),
         "device.name", "is not a string");
    const json& cases = report["cases"];
    for (size_t i = 0; i < cases.size(); ++i) {
        const std::string e = "cases[" + std::to_string(i) + "]";
        const json& c = cases[i];
        need(c.is_object(), e, "is not an object");
        for (const char* key : {"scene", "axis", "variant"})
            need(c.contains(key) && c[key].is_string(), e + "." + key, "is not a string");
        for (const auto& [group, key] : {std::pair{"gpu_ms", "median"}, std::pair{"error", "mean_abs"}})
            need(c.contains(group) && c[group].is_object() && c[group].contains(key) &&
                     c[group][key].is_number(),
                 e + "." + group + "." + key, "is not a number");
    }
}

// phonglab-raw --serve, a pipe each way: the bench asks for N frames, the program answers with one line. Kept
// running, it takes turns with phonglab at no process start per turn.
struct RawServer {
    pid_t pid = -1;
    std::FILE* to = nullptr;
    std::FILE* from = nullptr;
};

bool startRaw(RawServer& s, const std::string& exe, uint32_t w, uint32_t h) {
    int toChild[2], fromChild[2]; // close-on-exec: the program inherits only its stdin and stdout
    if (pipe2(toChild, O_CLOEXEC) != 0) return false;
    if (pipe2(fromChild, O_CLOEXEC) != 0) {
        close(toChild[0]), close(toChild[1]);
        return false;
    }
    const std::string ws = std::to_string(w), hs = std::to_string(h);
    s.pid = fork();
    if (s.pid == 0) {
        std::signal(SIGPIPE, SIG_DFL);
        dup2(toChild[0], STDIN_FILENO); // dup2 clears close-on-exec on the copies
        dup2(fromChild[1], STDOUT_FILENO);
        execl(exe.c_str(), exe.c_str(), ws.c_str(), hs.c_str(), "--serve", static_cast<char*>(nullptr));
        _exit(127);
    }
    close(toChild[0]), close(fromChild[1]);
    s.to = s.pid > 0 ? fdopen(toChild[1], "w") : nullptr;
    s.from = s.pid > 0 ? fdopen(fromChild[0], "r") : nullptr;
    if (!s.to) close(toChild[1]); // with both ends closed the program reads EOF and leaves
    if (!s.from) close(fromChild[0]);
    return s.to && s.from;
}

double rawFrames(RawServer& s, int frames) {
    double ms = NAN;
    char line[512] = {};
    if (std::fprintf(s.to, "%d\n", frames) > 0 && std::fflush(s.to) == 0 &&
        std::fgets(line, sizeof line, s.from))
        std::sscanf(line, "gpu_ms_median=%lf", &ms);
    return ms;
}

// Ends the program; true when it exited cleanly (no validation message, no failed call).
bool stopRaw(RawServer& s) {
    if (s.to) std::fclose(s.to); // EOF: the program leaves its loop
    if (s.from) std::fclose(s.from);
    if (s.pid <= 0) return false;
    int status = 0;
    pid_t done;
    do
        done = waitpid(s.pid, &status, 0);
    while (done < 0 && errno == EINTR);
    return done == s.pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

using Progress = std::function<void(const std::string&)>;

// The device and the build, as the report names them.
json deviceReport(const Context& ctx) {
    const char* threads = std::getenv("LP_NUM_THREADS");
    return {{"name", ctx.properties.deviceName},
            {"driver", ctx.driverName},
            {"type", deviceTypeName(ctx.properties.deviceType)},
            {"lp_num_threads", threads ? threads : "unset"},
            {"cpu_cores", std::thread::hardware_concurrency()},
            {"build_type", buildType()},
            {"pipeline_executable_properties", ctx.pipelineExecutableProperties},
            {"features", ctx.featuresUsed}};
}

// Every case of one scene along the accuracy axes: timed, and its error against the scene's truth. Cases the
// device cannot run go to `skipped` with the reason.
void benchScene(Context& ctx, const std::string& path, const Scene& loaded, const BenchOptions& o,
                const std::string& counter, json& cases, json& skipped, const Progress& progress) {
    std::vector<Case> list = casesFor(path, loaded, o);
    std::map<std::pair<bool, Specular>, Truth> truths; // one per kind, shared by the scene's cases
    auto truth = [&](const Case& c) -> const Truth& {
        auto key = std::make_pair(c.supersampledReference, c.settings.variant.specular);
        auto it = truths.find(key);
        if (it == truths.end()) it = truths.emplace(key, truthFor(loaded, c)).first;
        return it->second;
    };
    for (size_t ci = 0; ci < list.size(); ++ci) {
        const Case& c = list[ci];
        Precision p = c.settings.variant.precision;
        if ((p == Precision::Float16 && !ctx.shaderFloat16) ||
            (p == Precision::Float64 && !ctx.shaderFloat64)) {
            skipped.push_back(
                {{"scene", c.scene},
                 {"axis", c.axis},
                 {"variant", c.variant},
                 {"reason", std::string("the device has no ") + name(p) + " shader arithmetic"}});
            continue;
        }
        progress("[" + counter + " " + c.scene + "] " + std::to_string(ci + 1) + "/" +
                 std::to_string(list.size()) + " " + c.axis + ": " + c.variant);
        Scene scene = c.tessellation ? withTessellatedSpheres(loaded, c.tessellation) : loaded;
        if (c.filtering)
            for (SceneTexture& t : scene.textures)
                t.sampler = withFiltering(t.sampler, *c.filtering);
        if (c.filtering == Filtering::Anisotropic && !ctx.samplerAnisotropy) {
            skipped.push_back({{"scene", c.scene},
                               {"axis", c.axis},
                               {"variant", c.variant},
                               {"reason", "the device has no samplerAnisotropy"}});
            continue;
        }
        Renderer r;
        createRenderer(r, ctx, scene);
        Measured m = measure(r, scene, c.settings, o.warmup, o.frames);
        destroyRenderer(r);
        json row = {{"scene", c.scene},
                    {"axis", c.axis},
                    {"variant", c.variant},
                    {"triangles", scene.triangleCount()},
                    {"gpu_ms",
                     {{"median", percentile(m.gpuMs, 0.5)},
                      {"p10", percentile(m.gpuMs, 0.1)},
                      {"p90", percentile(m.gpuMs, 0.9)}}},
                    {"cpu_ms", {{"median", percentile(m.cpuMs, 0.5)}}},
                    {"fragment_invocations", ctx.pipelineStatistics ? json(m.fragments) : json(nullptr)},
                    {"error", errorOf(m.frame, truth(c))}};
        cases.push_back(row);
    }
}

// Time against the number of lights, every light on every pixel: the cost per light itself.
json lightScaling(Context& ctx, const BenchOptions& o, const Progress& progress) {
    Scene many = loadScene(o.sceneDir + "/lights256.gltf");
    std::vector<double> xs, ys;
    json points = json::array();
    for (uint32_t n : {1u, 8u, 64u, 256u}) {
        progress("scaling: " + std::to_string(n) + " lights");
        Scene s = many;
        s.lights.resize(n);
        Renderer r;
        RendererOptions ro;
        ro.lightLists = false; // every light on every pixel: the cost per light itself
        createRenderer(r, ctx, s, ro);
        FrameSettings fs;
        fs.width = o.width;
        fs.height = o.height;
        Measured m = measure(r, s, fs, 1, o.quick ? 3 : 10);
        destroyRenderer(r);
        double ms = percentile(m.gpuMs, 0.5);
        xs.push_back(n);
        ys.push_back(ms);
        points.push_back({{"lights", n}, {"gpu_ms", ms}});
    }
    double mp = double(o.width) * o.height / 1e6;
    json f = fit(xs, ys);
    f["slope_ms_per_light_per_megapixel"] = f["slope_ms"].get<double>() / mp;
    return {{"scene", "lights256 (first N lights, no light lists)"}, {"points", points}, {"fit", f}};
}

// Time against resolution, on the lab's scene.
json resolutionScaling(Context& ctx, const BenchOptions& o, const Progress& progress) {
    Scene lab = loadScene(o.sceneDir + "/lab08.gltf");
    std::vector<std::pair<uint32_t, uint32_t>> sizes =
        o.quick ? std::vector<std::pair<uint32_t, uint32_t>>{{320, 240}, {640, 480}, {1280, 720}}
                : std::vector<std::pair<uint32_t, uint32_t>>{
                      {320, 240}, {640, 480}, {1280, 720}, {1920, 1080}, {3840, 2160}};
    std::vector<double> xs, ys;
    json points = json::array();
    Renderer r;
    createRenderer(r, ctx, lab);
    for (auto [w, h] : sizes) {
        progress("scaling: " + std::to_string(w) + "x" + std::to_string(h));
        FrameSettings fs;
        fs.width = w;
        fs.height = h;
        Measured m = measure(r, lab, fs, 1, o.quick ? 3 : 10);
        double ms = percentile(m.gpuMs, 0.5), mp = double(w) * h / 1e6;
        xs.push_back(mp);
        ys.push_back(ms);
        points.push_back(
            {{"size", std::to_string(w) + "x" + std::to_string(h)}, {"megapixels", mp}, {"gpu_ms", ms}});
    }
    destroyRenderer(r);
    json f = fit(xs, ys);
    f["slope_ms_per_megapixel"] = f["slope_ms"];
    return {{"scene", "lab08"}, {"points", points}, {"fit", f}};
}

// Close to the limit: the lab's sphere and floor under its spot light, against phonglab-raw, the minimal
// hand-written program that records the same draw once and submits it again and again.
json limitAgainstRaw(Context& ctx, const BenchOptions& o, const Progress& progress) {
    uint32_t w = o.quick ? 640 : 1920, h = o.quick ? 360 : 1080;
    progress("limit: lab08's sphere and floor at " + std::to_string(w) + "x" + std::to_string(h) +
             " against phonglab-raw");
    Scene lab = loadScene(o.sceneDir + "/lab08.gltf");
    Scene plain = lab; // the sphere (draw 0) and the floor (draw 3); the boxes go
    plain.draws = {lab.draws[0], lab.draws[3]};
    toggleSpot(plain.lights[0]); // the lab's spot, as F makes it
    Renderer r;
    createRenderer(r, ctx, plain);
    FrameSettings fs;
    fs.width = w;
    fs.height = h;
    // Turns of the two, one after the other, so that both see the same load on a shared machine; the
    // ratio is the median of the turns' ratios.
    const int rounds = o.quick ? 3 : 15, frames = 10;
    // A raw program that died answers NaN rather than killing the bench with SIGPIPE.
    auto previousSigpipe = std::signal(SIGPIPE, SIG_IGN);
    RawServer raw;
    bool rawRan = startRaw(raw, o.rawExe, w, h);
    std::vector<double> ours, cpu, raws, ratios;
    for (int round = 0; round < rounds && rawRan; ++round) {
        Measured m = measure(r, plain, fs, 3, frames);
        double ms = rawFrames(raw, frames);
        ours.push_back(percentile(m.gpuMs, 0.5));
        cpu.push_back(percentile(m.cpuMs, 0.5));
        if (!std::isfinite(ms)) break;
        raws.push_back(ms);
        ratios.push_back(ours.back() / ms);
    }
    rawRan = stopRaw(raw) && rawRan;
    std::signal(SIGPIPE, previousSigpipe);
    destroyRenderer(r);
    json limit = {{"size", std::to_string(w) + "x" + std::to_string(h)},
                  {"rounds", rounds},
                  {"frames_per_round", frames},
                  {"phonglab_gpu_ms", percentile(ours, 0.5)},
                  {"cpu_ms", percentile(cpu, 0.5)}};
    if (rawRan && ratios.size() == size_t(rounds)) {
        limit["raw_vulkan_gpu_ms"] = percentile(raws, 0.5);
        limit["ratio"] = percentile(ratios, 0.5);
        limit["ratio_per_round"] = ratios;
    } else {
        limit["raw_vulkan_gpu_ms"] = nullptr;
        limit["note"] = "phonglab-raw failed or could not be run: " + o.rawExe;
    }
    return limit;
}

// report.md: the cases' table, the scaling fits and the limit.
std::string reportMarkdown(const json& report, const BenchOptions& o) {
    const json& cases = report["cases"];
    std::ostringstream md;
    md << "# phonglab bench\n\n"
       << markdownText(report["device"]["name"].get<std::string>()) << " ("
       << markdownText(report["device"]["driver"].get<std::string>())
       << "), LP_NUM_THREADS=" << markdownText(report["device"]["lp_num_threads"].get<std::string>()) << ", "
       << std::thread::hardware_concurrency() << " CPU cores, " << buildType() << " build; " << o.width << "x"
       << o.height << ", median of " << o.frames << " frames after " << o.warmup << " warm-up frames.\n\n";
    md << "| scene | axis | variant | triangles | GPU ms (median) | p10..p90 | CPU ms | fragment invocations "
          "| mean abs "
          "error | max abs error | PSNR dB | > 1/255 |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    char buf[512];
    for (const json& c : cases) {
        std::snprintf(
            buf, sizeof buf,
            "| %s | %s | %s | %zu | %.2f | %.2f..%.2f | %.3f | %s | %.2e | %.2e | %.1f | %.1f%% |\n",
            markdownText(c["scene"].get<std::string>()).c_str(), c["axis"].get<std::string>().c_str(),
            c["variant"].get<std::string>().c_str(), c["triangles"].get<size_t>(),
            c["gpu_ms"]["median"].get<double>(), c["gpu_ms"]["p10"].get<double>(),
            c["gpu_ms"]["p90"].get<double>(), c["cpu_ms"]["median"].get<double>(),
            c["fragment_invocations"].is_null()
                ? "n/a"
                : std::to_string(c["fragment_invocations"].get<uint64_t>()).c_str(),
            c["error"]["mean_abs"].get<double>(), c["error"]["max_abs"].get<double>(),
            c["error"]["psnr_db"].get<double>(), 100 * c["error"]["share_over_1_255"].get<double>());
        md << buf;
    }
    for (const json& s : report["skipped"])
        md << "\nSkipped: " << markdownText(s["scene"].get<std::string>()) << ", "
           << s["axis"].get<std::string>() << " " << s["variant"].get<std::string>() << ": "
           << markdownText(s["reason"].get<std::string>()) << ".\n";
    md << "\n## Scaling\n\n";
    const json& sl = report["scaling"]["lights"];
    md << "Lights (" << markdownText(sl["scene"].get<std::string>()) << "): ";
    for (const json& p : sl["points"]) {
        std::snprintf(buf, sizeof buf, "%d: %.2f ms; ", p["lights"].get<int>(), p["gpu_ms"].get<double>());
        md << buf;
    }
    std::snprintf(buf, sizeof buf, "slope %.4f ms per light (%.4f ms per light per megapixel), R^2 %.4f.\n\n",
                  sl["fit"]["slope_ms"].get<double>(),
                  sl["fit"]["slope_ms_per_light_per_megapixel"].get<double>(), sl["fit"]["r2"].get<double>());
    md << buf;
    const json& sr = report["scaling"]["resolution"];
    md << "Resolution (" << markdownText(sr["scene"].get<std::string>()) << "): ";
    for (const json& p : sr["points"]) {
        std::snprintf(buf, sizeof buf, "%s: %.2f ms; ", p["size"].get<std::string>().c_str(),
                      p["gpu_ms"].get<double>());
        md << buf;
    }
    std::snprintf(buf, sizeof buf, "slope %.3f ms per megapixel, R^2 %.4f.\n",
                  sr["fit"]["slope_ms"].get<double>(), sr["fit"]["r2"].get<double>());
    md << buf;

    const json& lim = report["limit"];
    if (lim.contains("ratio")) {
        std::snprintf(
            buf, sizeof buf,
            "\n## Close to the limit\n\nlab08's sphere and floor, one spot light, %s: phonglab "
            "%.2f ms per frame, the minimal Vulkan program (tools/raw/raw_vulkan.cpp) %.2f ms: %.2fx "
            "(median of %d rounds of %d frames each, the two taking turns).\n",
            lim["size"].get<std::string>().c_str(), lim["phonglab_gpu_ms"].get<double>(),
            lim["raw_vulkan_gpu_ms"].get<double>(), lim["ratio"].get<double>(), lim["rounds"].get<int>(),
            lim["frames_per_round"].get<int>());
        md << buf;
    }
    return md.str();
}

} // namespace

int replotBench(const std::string& dir) {
    std::filesystem::path out(dir);
    const std::string file = (out / "report.json").string();
    // A report someone else may have written: a regular file (no FIFO), at most 16 MiB (a full bench writes
    // about 100 KB), its members checked before they are read.
    const std::vector<unsigned char> bytes = readUntrustedFile(file, uint64_t(16) << 20);
    const json report = json::parse(bytes.begin(), bytes.end(), nullptr, false);
    if (report.is_discarded()) throw Error(file + ": is not JSON; not a bench report");
    checkReplotInput(file, report);
    writeOutputs(
        {{out / "pareto.svg", paretoSvg(report["cases"], report["device"]["name"].get<std::string>())}});
    std::printf("%s\n", printable((out / "pareto.svg").string()).c_str());
    return 0;
}

int runBench(const BenchOptions& o) {
    std::vector<std::string> scenes = o.scenes;
    if (scenes.empty())
        scenes = o.quick
                     ? std::vector<std::string>{o.sceneDir + "/interpolation.gltf"}
                     : std::vector<std::string>{o.sceneDir + "/lab08.gltf", o.sceneDir + "/multilight.gltf",
                                                o.sceneDir + "/interpolation.gltf"};
    std::vector<Scene> loaded;
    for (const std::string& s : scenes)
        loaded.push_back(loadScene(s)); // all errors before any work

    Context ctx;
    createContext(ctx, o.context);
    json report;
    report["device"] = deviceReport(ctx);
    report["settings"] = {{"size", std::to_string(o.width) + "x" + std::to_string(o.height)},
                          {"pipeline", o.uber ? "uber" : "specialized"},
                          {"warmup_frames", o.warmup},
                          {"frames", o.frames},
                          {"quick", o.quick}};
    report["skipped"] = json::array();
    json cases = json::array();
    auto progress = [&](const std::string& line) {
        std::fprintf(stderr, "phonglab bench: %s\n", line.c_str());
        std::fflush(stderr);
    };
    try {
        for (size_t si = 0; si < scenes.size(); ++si)
            benchScene(ctx, scenes[si], loaded[si], o,
                       std::to_string(si + 1) + "/" + std::to_string(scenes.size()), cases, report["skipped"],
                       progress);
        report["scaling"] = {{"lights", lightScaling(ctx, o, progress)},
                             {"resolution", resolutionScaling(ctx, o, progress)}};
        report["limit"] = limitAgainstRaw(ctx, o, progress);
    } catch (...) {
        destroyContext(ctx);
        throw;
    }
    destroyContext(ctx);
    checkValidation(ctx);
    report["cases"] = cases;

    const std::string md = reportMarkdown(report, o);
    std::filesystem::path out(o.outDir);
    std::filesystem::create_directories(out); // only now: a failed run leaves nothing behind
    writeOutputs({{out / "report.json", report.dump(1, ' ', false, json::error_handler_t::replace) + "\n"},
                  {out / "report.md", md},
                  {out / "pareto.svg", paretoSvg(cases, report["device"]["name"].get<std::string>())}});
    std::printf("%s\n", printable((out / "report.md").string()).c_str());
    return 0;
}

} // namespace pl
