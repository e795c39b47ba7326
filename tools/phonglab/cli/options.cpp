#include "cli/options.h"

#include "core/exposure.h"
#include "core/output_files.h"
#include "scene/load_scene.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>

namespace pl::cli {

const char* const kFrameOptionsHelp = R"(  --size WxH                 output size (default 1280x720)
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
  --separate-draws           one draw call per primitive or material run, as the file has them, not merged
                             by material (the same frame; to measure what merging saves)
)";

const char* const kDeviceOptionsHelp =
    R"(  --device NAME              substring of the Vulkan device name (or PHONGLAB_DEVICE)
  --validation               Khronos validation layer on; any message it reports fails (or PHONGLAB_VALIDATION=1)
)";

const std::vector<std::string> kFrameValued = {
    "--size", "--interp", "--lighting", "--specular", "--camera",    "--asset-root", "--background",
    "--out",  "--float",  "--device",   "--pipeline", "--precision", "--exposure",   "--noperspective-path"};
const std::vector<std::string> kFrameFlags = {"--validation", "--srgb", "--no-default-lights",
                                              "--toggle-spot", "--separate-draws"};

std::vector<std::string> Args::all(const std::string& k) const {
    std::vector<std::string> out;
    for (const auto& [key, value] : every)
        if (key == k) out.push_back(value);
    return out;
}

std::string Args::get(const std::string& k, const std::string& fallback) const {
    auto it = values.find(k);
    return it == values.end() ? fallback : it->second;
}

Args parse(int argc, char** argv, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags) {
    Args a;
    for (int i = 0; i < argc; ++i) {
        std::string s = argv[i];
        if (s.rfind("--", 0) != 0) {
            a.positional.push_back(s);
            continue;
        }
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

long long countOption(const Args& a, const std::string& key, long long fallback, long long min,
                      long long max) {
    if (!a.has(key)) return fallback;
    std::string text = a.get(key);
    char* end = nullptr;
    errno = 0;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end || v < min || v > max || errno == ERANGE)
        throw Usage(key + ": '" + text + "' is not a whole number " +
                    (max == LLONG_MAX ? ">= " + std::to_string(min)
                                      : "in " + std::to_string(min) + ".." + std::to_string(max)));
    return v;
}

bool parseWholeNumber(std::string_view text, uint64_t max, uint64_t& out) {
    if (text.empty() || text.size() > 20) return false;
    uint64_t v = 0;
    for (char c : text) {
        if (c < '0' || c > '9') return false; // no sign, space or exponent: sscanf's %u took "-1" and wrapped
        const uint64_t digit = uint64_t(c - '0');
        if (v > (max - digit) / 10) return false;
        v = v * 10 + digit;
    }
    out = v;
    return true;
}

bool parseNumberPair(const std::string& text, std::string_view separators, uint64_t max, uint64_t& a,
                     uint64_t& b) {
    const size_t at = text.find_first_of(separators);
    return at != std::string::npos && parseWholeNumber(std::string_view(text).substr(0, at), max, a) &&
           parseWholeNumber(std::string_view(text).substr(at + 1), max, b);
}

void parseSize(const std::string& s, uint32_t& w, uint32_t& h) {
    uint64_t a = 0, b = 0;
    if (!parseNumberPair(s, "xX", 16384, a, b) || a == 0 || b == 0)
        throw Usage("--size: '" + s + "' is not WxH with 1..16384");
    w = uint32_t(a);
    h = uint32_t(b);
}

namespace {

template <class T> bool assign(const std::optional<T>& parsed, T& out) {
    if (parsed) out = *parsed;
    return parsed.has_value();
}

std::optional<bool> parseUber(const std::string& s) {
    if (s == "specialized") return false;
    if (s == "uber") return true;
    return std::nullopt;
}

// One row per option that names one of a few choices: its key, the choices as the error lists them, and
// where a valid value goes in the frame's settings.
struct ChoiceOption {
    const char* key;
    const char* choices;
    bool (*apply)(const std::string& value, FrameSettings& f);
};

const ChoiceOption kChoiceOptions[] = {
    {"--interp", "smooth, flat or noperspective",
     [](const std::string& v, FrameSettings& f) { return assign(parseInterp(v), f.variant.interp); }},
    {"--lighting", "fragment or vertex",
     [](const std::string& v, FrameSettings& f) { return assign(parseLighting(v), f.variant.lighting); }},
    {"--specular", "blinn or phong",
     [](const std::string& v, FrameSettings& f) { return assign(parseSpecular(v), f.variant.specular); }},
    {"--precision", "float16, float32 or float64",
     [](const std::string& v, FrameSettings& f) { return assign(parsePrecision(v), f.variant.precision); }},
    {"--pipeline", "specialized or uber",
     [](const std::string& v, FrameSettings& f) { return assign(parseUber(v), f.uber); }},
};

[[noreturn]] void notOneOf(const std::string& key, const std::string& value, const std::string& choices) {
    throw Usage(key + ": '" + value + "' is not " + choices);
}

} // namespace

FrameSettings frameSettings(const Args& a) {
    FrameSettings f;
    if (a.has("--size")) parseSize(a.get("--size"), f.width, f.height);
    for (const ChoiceOption& option : kChoiceOptions)
        if (a.has(option.key) && !option.apply(a.get(option.key), f))
            notOneOf(option.key, a.get(option.key), option.choices);
    if (a.has("--exposure")) {
        auto e = parseExposure(a.get("--exposure"));
        if (!e) notOneOf("--exposure", a.get("--exposure"), "auto or a number of stops in [-64, 64]");
        f.autoExposure = e->automatic;
        f.exposureEv = e->ev;
    }
    if (a.has("--background")) {
        double r, g, b;
        char extra;
        if (std::sscanf(a.get("--background").c_str(), "%lf,%lf,%lf%c", &r, &g, &b, &extra) != 3)
            notOneOf("--background", a.get("--background"), "R,G,B");
        f.background = {r, g, b};
    }
    return f;
}

NoPerspectivePath noperspectivePath(const Args& a) {
    auto path = parseNoPerspectivePath(a.get("--noperspective-path", "auto"));
    if (!path) notOneOf("--noperspective-path", a.get("--noperspective-path"), "auto, qualifier or smooth-w");
    return *path;
}

RendererOptions rendererOptions(const Args& a) {
    RendererOptions ro;
    ro.noperspective = noperspectivePath(a);
    ro.mergeDraws = !a.flag("--separate-draws");
    return ro;
}

LoadOptions loadOptions(const Args& a) {
    LoadOptions o;
    o.cameraIndex = int(countOption(a, "--camera", -1, 0, INT_MAX));
    o.assetRoot = a.get("--asset-root");
    o.defaultLights = !a.flag("--no-default-lights");
    o.toggleSpots = a.flag("--toggle-spot");
    return o;
}

ContextOptions contextOptions(const Args& a) {
    ContextOptions o;
    o.validation = a.flag("--validation");
    o.deviceFilter = a.get("--device");
    return o;
}

LabBindings labBindings(const Args& a) {
    LabBindings bindings = frameworkBindings();
    for (const std::string& mapping : a.all("--uniform")) {
        std::string problem;
        if (!addLabBinding(bindings, mapping, problem)) throw Usage("--uniform " + problem);
    }
    return bindings;
}

Scene loadWarned(const std::string& path, const LoadOptions& options) {
    Scene scene = loadScene(path, options);
    for (const std::string& w : scene.warnings)
        std::fprintf(stderr, "phonglab: warning: %s\n", w.c_str());
    return scene;
}

Scene loadFor(const Args& a) {
    if (a.positional.size() != 1) throw Usage("expects exactly one SCENE");
    return loadWarned(a.positional[0], loadOptions(a));
}

Scene loadWhileDeviceStarts(const Args& a, Context& ctx,
                            const std::function<void(const Scene&)>& thenOnLoadThread) {
    if (a.positional.size() != 1) throw Usage("expects exactly one SCENE");
    // Only while the device is still starting is the load thread's extra work free: a big scene's load
    // outlasts the device, and then the frame does that work itself rather than wait for it here.
    std::atomic<bool> deviceStarting{true};
    std::future<Scene> loading = std::async(std::launch::async, [&a, &thenOnLoadThread, &deviceStarting] {
        Scene scene = loadFor(a);
        if (thenOnLoadThread && deviceStarting.load()) thenOnLoadThread(scene);
        return scene;
    });
    std::exception_ptr deviceFailed;
    try {
        createContext(ctx, contextOptions(a));
    } catch (...) {
        deviceFailed = std::current_exception();
    }
    deviceStarting = false;
    try {
        Scene scene = loading.get();
        if (deviceFailed) std::rethrow_exception(deviceFailed);
        return scene;
    } catch (...) {
        destroyContext(ctx);
        throw;
    }
}

Phases::Phases() : on_(std::getenv("PHONGLAB_PHASES") != nullptr), last_(std::chrono::steady_clock::now()) {}

void Phases::done(const char* phase) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    char text[64];
    std::snprintf(text, sizeof text, "%s%s %.1f ms", line_.empty() ? "" : ", ", phase,
                  std::chrono::duration<double, std::milli>(now - last_).count());
    line_ += text;
    last_ = now;
}

Phases::~Phases() {
    if (on_ && !line_.empty()) std::fprintf(stderr, "phonglab: phases: %s\n", line_.c_str());
}

void writeFrameOutputs(const std::string& scene, const FrameSettings& settings, Image color,
                       const std::vector<uint32_t>& ids, const std::string& png, const std::string& pfm,
                       bool srgb) {
    requireFinite(color, scene);
    exposeImage(color, ids, exposureScale({settings.autoExposure, settings.exposureEv}, color, ids));
    std::vector<OutputFile> outputs;
    if (!png.empty()) outputs.push_back({png, encodePng(color, srgb)});
    if (!pfm.empty()) outputs.push_back({pfm, encodePfm(color)});
    writeFilesAtomically(outputs);
}

} // namespace pl::cli
