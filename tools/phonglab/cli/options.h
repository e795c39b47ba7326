#pragma once
// The command line's shared parts (README.md, "Using it"): the argument parser, the options every frame
// command takes, and one Vulkan lifecycle for the headless commands. Each command family has its file here.
#include "core/image.h"
#include "lab/lab_uniforms.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "vulkan/vk_context.h"

#include <chrono>
#include <climits>
#include <future>
#include <map>
#include <stdexcept>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace pl::cli {

// Bad usage: main prints it with the command's name and exits 2.
struct Usage : std::runtime_error {
    using std::runtime_error::runtime_error;
};

extern const char* const kFrameOptionsHelp;  // the options frameSettings and loadOptions read
extern const char* const kDeviceOptionsHelp; // --device, --validation

struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values;
    std::map<std::string, bool> flags;
    std::vector<std::pair<std::string, std::string>> every; // each value in order, for repeatable options

    std::vector<std::string> all(const std::string& k) const;
    bool has(const std::string& k) const { return values.count(k) > 0; }
    std::string get(const std::string& k, const std::string& fallback = "") const;
    bool flag(const std::string& k) const { return flags.count(k) > 0; }
};

// Options that take a value, per command; everything else starting with -- is a flag of that command.
Args parse(int argc, char** argv, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags);
bool wantsHelp(int argc, char** argv);

// The options of render, reference, compare and explain.
extern const std::vector<std::string> kFrameValued;
extern const std::vector<std::string> kFrameFlags;

double realOption(const Args& a, const std::string& key, double fallback, double min);
// A whole-number option in [min, max] (the int or unsigned it is kept in), or Usage.
long long countOption(const Args& a, const std::string& key, long long fallback, long long min,
                      long long max = LLONG_MAX);
void parseSize(const std::string& s, uint32_t& w, uint32_t& h);
// A whole number written as digits alone (no sign, space or exponent), at most `max`; false otherwise.
bool parseWholeNumber(std::string_view text, uint64_t max, uint64_t& out);
// Two of them either side of the first of `separators` ("64x48", "3,7").
bool parseNumberPair(const std::string& text, std::string_view separators, uint64_t max, uint64_t& a,
                     uint64_t& b);

FrameSettings frameSettings(const Args& a);
LoadOptions loadOptions(const Args& a);
ContextOptions contextOptions(const Args& a);
NoPerspectivePath noperspectivePath(const Args& a);
LabBindings labBindings(const Args& a); // the framework's names and each --uniform NAME=QUANTITY

// A scene, its warnings printed one line each.
Scene loadWarned(const std::string& path, const LoadOptions& options);
Scene loadFor(const Args& a); // the one positional SCENE

// Runs `work` with a renderer for the scene on the chosen device, tears both down whatever happens, and fails
// when the validation layer reported anything: the headless commands' one Vulkan lifecycle. `tornDown` runs
// once both are gone, before the validation check.
RendererOptions rendererOptions(const Args& a);

template <class Work, class TornDown = void (*)()>
auto withRendererOn(
    Context& ctx, const Scene& scene, const RendererOptions& ro, Work work, TornDown tornDown = [] {}) {
    Renderer renderer;
    try {
        createRenderer(renderer, ctx, scene, ro);
        auto result = work(renderer);
        destroyRenderer(renderer);
        destroyContext(ctx);
        tornDown();
        checkValidation(ctx);
        return result;
    } catch (...) {
        destroyRenderer(renderer);
        destroyContext(ctx);
        throw;
    }
}

template <class Work> auto withRenderer(const Args& a, const Scene& scene, Work work) {
    Context ctx;
    createContext(ctx, contextOptions(a));
    return withRendererOn(ctx, scene, rendererOptions(a), work);
}

// The one SCENE, loaded on a second thread while `ctx` starts the device on this one: neither needs the
// other, and a small scene's load then costs no time of its own (docs/bench.md, "Start-up"). A scene that
// fails is reported before a device that fails, as when they ran in turn; either way ctx is left empty.
// thenOnLoadThread runs on the load thread once the scene is in, if the device is still starting then (render
// specializes its modules there).
Scene loadWhileDeviceStarts(const Args& a, Context& ctx,
                            const std::function<void(const Scene&)>& thenOnLoadThread = {});

// Where a command's time goes, phase by phase, for the start-up benchmark
// (tools/scripts/bench/bench_start.py): with PHONGLAB_PHASES set, one line on stderr at the end, "phonglab:
// phases: load 9.1 ms, device 55.0 ms, ...".
class Phases {
  public:
    Phases();
    void done(const char* phase); // the phase since the last one ended
    ~Phases();

  private:
    bool on_;
    std::chrono::steady_clock::time_point last_;
    std::string line_;
};

// A frame's image outputs: checked for non-finite values, exposed (exposure.h), and all written or none
// (output_files.h). An empty path writes no such file.
void writeFrameOutputs(const std::string& scene, const FrameSettings& settings, Image color,
                       const std::vector<uint32_t>& ids, const std::string& png, const std::string& pfm,
                       bool srgb);

} // namespace pl::cli
