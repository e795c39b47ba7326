#include "scene/obj_scene.h"
#include "core/error.h"
#include "scene/derived_textures.h"
#include "scene/scene_textures.h"
#include "core/untrusted_file.h"
#include "core/constants.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <memory>
#include <sstream>
#include <streambuf>
#include <string_view>
#include <unordered_map>

namespace pl {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& element, const std::string& problem) {
    throw Error(name + ": " + element + ": " + problem);
}

// Opens the .mtl files an OBJ names, inside the allowed folder only. A missing .mtl is a warning, as in the
// lab framework (its plane50.obj names one that was never shipped); one that leaves the folder is an error.
struct ConfinedMaterials : tinyobj::MaterialReader {
    std::string name, sceneDir, root;
    std::vector<std::string>* warnings = nullptr;
    std::string refused;

    bool operator()(const std::string& matId, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* matMap, std::string* warn, std::string* err) override {
        std::string problem;
        std::string path = resolveInside(root, sceneDir, matId, problem);
        if (problem == "does not exist in the scene's folder") {
            warnings->push_back(name + ": mtllib '" + matId + "' " + problem +
                                "; the default material is used");
            return false;
        }
        if (!problem.empty()) {
            refused = "mtllib '" + matId + "' " + problem;
            return false;
        }
        std::vector<unsigned char> bytes = readUntrustedFile(path);
        std::string contents(bytes.begin(), bytes.end());
        if (std::string bad = badTextureOption(contents); !bad.empty()) {
            refused = "mtllib '" + matId + "': " + bad;
            return false;
        }
        std::istringstream text(std::move(contents));
        tinyobj::LoadMtl(matMap, materials, &text, warn, err);
        return true;
    }

    // A number as tinyobjloader writes them: digits, a sign, a point, an exponent (no nan, inf or hex).
    static bool finiteNumber(const std::string& v) {
        if (v.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        return end != v.c_str() && *end == '\0' && std::isfinite(d);
    }

    // tinyobjloader reads a texture option's value that is not a number (nan, inf, abc) as the option's
    // default, silently: such a value is refused here, quoted, with its line. Empty when every -bm, -boost,
    // -o, -s, -t and -mm value is a finite number.
    static std::string badTextureOption(const std::string& text) {
        std::istringstream lines(text);
        std::string line;
        for (size_t number = 1; std::getline(lines, line); ++number) {
            std::istringstream words(line);
            std::vector<std::string> w;
            for (std::string word; words >> word;)
                w.push_back(word);
            if (w.empty() || !(w[0].rfind("map_", 0) == 0 || w[0] == "bump" || w[0] == "norm" ||
                               w[0] == "disp" || w[0] == "decal" || w[0] == "refl"))
                continue;
            // The last word is the file's name, never a value.
            for (size_t i = 1; i + 1 < w.size(); ++i) {
                const std::string& o = w[i];
                const size_t values = o == "-bm" || o == "-boost"           ? 1
                                      : o == "-o" || o == "-s" || o == "-t" ? 3
                                      : o == "-mm"                          ? 2
                                                                            : 0;
                // The first value must be there; the others (optional in the format) where a word that is
                // neither the name nor the next option stands in their place.
                for (size_t k = 1; k <= values && i + k + 1 < w.size(); ++k) {
                    const std::string& v = w[i + k];
                    if (k > 1 && v.size() > 1 && v[0] == '-' &&
                        std::isalpha(static_cast<unsigned char>(v[1])))
                        break;
                    if (!finiteNumber(v))
                        return "line " + std::to_string(number) + ": " + w[0] + " " + o + " '" + v +
                               "' is not a finite number";
                }
            }
        }
        return {};
    }
};

glm::dvec3 color(const std::string& name, const tinyobj::real_t* rgb, const std::string& element) {
    glm::dvec3 c(rgb[0], rgb[1], rgb[2]);
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(c[k]) || c[k] < 0)
            fail(name, element, "component " + std::to_string(k) + " is negative or not finite");
    return c;
}

// The texture maps of an MTL (docs/scenes.md, "OBJ and MTL"): their files found inside the scene's folder,
// each read once, and given to the scene's textures.
class ObjTextures {
  public:
    ObjTextures(const std::string& name, const std::string& sceneDir, const std::string& root, Scene& scene)
        : name_(name), sceneDir_(sceneDir), root_(root), maker_(scene), scene_(scene) {}

    // The scene texture of `file` as an MTL writes it, or -1 with a warning when the file is missing (find).
    int use(const std::string& element, const std::string& file, const tinyobj::texture_option_t& options,
            bool srgb) {
        return add(find(element, file), element, file, options, srgb);
    }
    // The scene texture of bytes `find` gave (-1 for none).
    int add(const std::vector<unsigned char>* bytes, const std::string& element, const std::string& file,
            const tinyobj::texture_option_t& options, bool srgb) {
        return bytes ? made(maker_.add(*bytes, label(element, file), srgb, samplerOf(options)), element, file)
                     : -1;
    }

    // A bump map's heights as a normal map (derived_textures.h), or the map itself where it is one already
    // (Blender writes its normal maps as map_Bump); -bm scales the relief.
    int bump(const std::string& element, const std::string& file, const tinyobj::texture_option_t& options) {
        const std::vector<unsigned char>* bytes = find(element, file);
        if (!bytes) return -1;
        const double strength = options.bump_multiplier;
        const Channel channel = channelFromImfchan(options.imfchan);
        const bool clamp = options.clamp;
        std::string key =
            "bump " + std::to_string(int(channel)) + " " + std::to_string(strength) + (clamp ? " clamp" : "");
        return made(maker_.addDerived(
                        {bytes}, label(element, file), false, samplerOf(options), key,
                        [=](const std::vector<SceneTextureMaker::Decoded>& in, std::string& note) {
                            if (!looksLikeNormalMap(*in[0]))
                                return std::make_shared<const Rgba8Image>(
                                    normalsFromHeights(*in[0], channel, strength, clamp));
                            note = "its colors are a normal map's, not heights: drawn as a normal map";
                            return strength == 1.0
                                       ? in[0]
                                       : std::make_shared<const Rgba8Image>(scaledNormals(*in[0], strength));
                        }),
                    element, file);
    }

    // The base color texture with map_d's alpha: map_Kd's texels (`color`, the bytes find gave; white without
    // them) and the alpha map's channel, resampled to map_Kd's size where the two differ; -1 without the
    // alpha map's file, which `find` has warned of.
    int withAlpha(const std::vector<unsigned char>* color, const tinyobj::texture_option_t& colorOptions,
                  const std::string& alphaElement, const std::string& alphaFile,
                  const tinyobj::texture_option_t& alphaOptions) {
        const std::vector<unsigned char>* alpha = find(alphaElement, alphaFile);
        if (!alpha) return -1;
        const Channel channel = channelFromImfchan(alphaOptions.imfchan);
        std::vector<const std::vector<unsigned char>*> sources = {alpha};
        if (color) sources.push_back(color);
        return made(maker_.addDerived(sources, label(alphaElement, alphaFile), true,
                                      samplerOf(color ? colorOptions : alphaOptions),
                                      "alpha " + std::to_string(int(channel)),
                                      [=](const std::vector<SceneTextureMaker::Decoded>& in, std::string&) {
                                          return std::make_shared<const Rgba8Image>(withAlphaFrom(
                                              in.size() > 1 ? in[1].get() : nullptr, *in[0], channel));
                                      }),
                    alphaElement, alphaFile);
    }

    // The bytes of `file` as an MTL writes it (backslashes as Windows exporters write them; a name whose
    // letter case differs from the file's is found, with a warning), each file read once; null with a
    // warning when the file is missing or the scene has all the textures it may.
    const std::vector<unsigned char>* find(const std::string& element, const std::string& file) {
        std::string reference = file;
        std::replace(reference.begin(), reference.end(), '\\', '/');
        std::string problem;
        std::string path = resolveInside(root_, sceneDir_, reference, problem);
        if (problem == "does not exist in the scene's folder") {
            const std::string found = withFoldedCase(reference);
            if (!found.empty()) {
                path = resolveInside(root_, sceneDir_, found, problem);
                if (problem.empty())
                    warnOnce("case " + file, element + " '" + file + "' is found as '" + found +
                                                 "' (the letter case differs)");
            }
        }
        if (problem == "does not exist in the scene's folder") {
            warnOnce("missing " + file, element + " '" + file + "' " + problem + "; it is not drawn");
            return nullptr;
        }
        if (!problem.empty()) throw Error(name_ + ": " + element + " '" + file + "' " + problem);
        auto it = files_.find(path);
        if (it == files_.end()) {
            // A file not read yet once the scene has all its textures: at most a shared one could use it.
            if (scene_.textures.size() >= kMaxSceneTextures) return overLimit(element, file), nullptr;
            it = files_.emplace(path, std::make_unique<std::vector<unsigned char>>(readUntrustedFile(path)))
                     .first;
        }
        return it->second.get();
    }
    void decodeAll() { maker_.decodeAll(); }

  private:
    void warn(const std::string& text) { scene_.warnings.push_back(name_ + ": " + text); }
    // One warning per cause (a missing file, the texture limit), however many materials meet it: 10,000
    // materials naming one missing file are one line.
    void warnOnce(const std::string& cause, const std::string& text) {
        if (warned_.insert(cause).second) warn(text);
    }
    void overLimit(const std::string& element, const std::string& file) {
        warnOnce("limit", element + " '" + file + "': more than " + std::to_string(kMaxSceneTextures) +
                              " textures; it and the rest past the limit are not drawn");
    }
    // A maker's answer: -1 past the limit, with its warning.
    int made(int texture, const std::string& element, const std::string& file) {
        if (texture < 0) overLimit(element, file);
        return texture;
    }
    std::string label(const std::string& element, const std::string& file) const {
        return name_ + ": " + element + " '" + file + "'";
    }
    static Sampler samplerOf(const tinyobj::texture_option_t& options) {
        Sampler sampler;
        if (options.clamp) sampler.wrapS = sampler.wrapT = Wrap::ClampToEdge;
        return sampler;
    }

    // The reference with each component matched to an entry of its folder regardless of letter case
    // (OBJ files made on Windows), or "" when some component has no such entry.
    std::string withFoldedCase(const std::string& reference) const {
        auto lower = [](std::string t) {
            for (char& ch : t)
                ch = char(std::tolower(static_cast<unsigned char>(ch)));
            return t;
        };
        std::filesystem::path at = sceneDir_, out;
        for (const auto& part : std::filesystem::path(reference)) {
            std::error_code ec;
            if (part == "." || part == "..") {
                at /= part;
                out /= part;
                continue;
            }
            std::string match;
            for (auto it = std::filesystem::directory_iterator(at, ec);
                 !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
                if (lower(it->path().filename().string()) == lower(part.string())) {
                    match = it->path().filename().string();
                    break;
                }
            if (match.empty()) return "";
            at /= match;
            out /= match;
        }
        return out.string();
    }

    std::string name_, sceneDir_, root_;
    SceneTextureMaker maker_;
    Scene& scene_;
    std::map<std::string, std::unique_ptr<std::vector<unsigned char>>> files_; // resolved path -> its bytes
    std::set<std::string> warned_;                                             // the causes warned of
};

// OBJ's texture options -o and -s as the coordinates' transform, in the MTL's own space (v up), then v
// flipped as the lab framework does: phonglab's v runs down its images.
glm::dmat3 objUvTransform(const tinyobj::texture_option_t& o) {
    glm::dmat3 flip(1, 0, 0, 0, -1, 0, 0, 1, 1),
        offset(1, 0, 0, 0, 1, 0, o.origin_offset[0], o.origin_offset[1], 1),
        scale(o.scale[0], 0, 0, 0, o.scale[1], 0, 0, 0, 1);
    return flip * offset * scale;
}

// The MTL's texture maps as the material's textures (docs/scenes.md, "OBJ and MTL").
void objMaps(const std::string& element, const tinyobj::material_t& m, ObjTextures& textures, Material& out,
             std::vector<std::string>& warnings, const std::string& name) {
    // map_Kd's file looked up once: it may be drawn with map_d's alpha, and map_Ka is compared with it.
    const std::vector<unsigned char>* diffuse =
        m.diffuse_texname.empty() ? nullptr : textures.find(element + " map_Kd", m.diffuse_texname);
    if (!m.alpha_texname.empty()) {
        out.baseColorTexture = textures.withAlpha(diffuse, m.diffuse_texopt, element + " map_d",
                                                  m.alpha_texname, m.alpha_texopt);
        // A map_d cuts out where its alpha is under one half, as glTF's MASK (d below 1 blends instead).
        if (out.baseColorTexture >= 0) out.alphaMode = AlphaMode::Mask, out.alphaCutoff = 0.5;
    }
    if (out.baseColorTexture < 0)
        out.baseColorTexture =
            textures.add(diffuse, element + " map_Kd", m.diffuse_texname, m.diffuse_texopt, true);
    // map_Kd multiplies Ka too; a map_Ka of another image takes its place there.
    if (!m.ambient_texname.empty()) {
        const std::vector<unsigned char>* ambient = textures.find(element + " map_Ka", m.ambient_texname);
        if (ambient && !(diffuse && *diffuse == *ambient))
            out.ambientTexture =
                textures.add(ambient, element + " map_Ka", m.ambient_texname, m.ambient_texopt, true);
    }
    if (!m.emissive_texname.empty())
        out.emissiveTexture = textures.use(element + " map_Ke", m.emissive_texname, m.emissive_texopt, true);
    if (!m.normal_texname.empty())
        out.normalTexture = textures.use(element + " norm", m.normal_texname, m.normal_texopt, false);
    if (!m.bump_texname.empty()) {
        // Past a slope of 1000 every normal lies flat on the surface; larger numbers only risk overflow.
        if (!(std::abs(m.bump_texopt.bump_multiplier) <= 1000))
            fail(name, element + " bump", "its -bm is not a number in [-1000, 1000]");
        if (out.normalTexture >= 0)
            warnings.push_back(name + ": " + element + ": bump '" + m.bump_texname +
                               "' is not drawn: the material's norm map is");
        else
            out.normalTexture = textures.bump(element + " bump", m.bump_texname, m.bump_texopt);
    }
    if (!m.specular_texname.empty())
        out.specularTexture = textures.use(element + " map_Ks", m.specular_texname, m.specular_texopt, true);
    const std::pair<const std::string*, const char*> notDrawn[] = {{&m.specular_highlight_texname, "map_Ns"},
                                                                   {&m.displacement_texname, "disp"},
                                                                   {&m.reflection_texname, "refl"}};
    for (const auto& [file, what] : notDrawn)
        if (!file->empty())
            warnings.push_back(name + ": " + element + ": " + what + " '" + *file + "' is not drawn yet");
}

Material material(const std::string& name, const tinyobj::material_t& m, ObjTextures& textures,
                  glm::dmat3& uvTransform, std::vector<std::string>& warnings) {
    const std::string element = "material '" + m.name + "'";
    Material out;
    out.name = m.name;
    out.ambient = color(name, m.ambient, element + " Ka");
    out.diffuse = color(name, m.diffuse, element + " Kd");
    out.specular = color(name, m.specular, element + " Ks");
    out.emissive = color(name, m.emission, element + " Ke");
    out.shininess = m.shininess;
    if (!std::isfinite(out.shininess) || out.shininess < 0)
        fail(name, element + " Ns", "is negative or not finite");
    for (const double v : {m.diffuse_texopt.origin_offset[0], m.diffuse_texopt.origin_offset[1],
                           m.diffuse_texopt.scale[0], m.diffuse_texopt.scale[1]})
        if (std::string problem = texCoordRangeProblem(v); !problem.empty())
            fail(name, element + " map_Kd", "a -o or -s option of " + problem);
    // One coordinate transform per material, as for glTF: map_Kd's options (docs/scenes.md).
    uvTransform = objUvTransform(m.diffuse_texopt);
    objMaps(element, m, textures, out, warnings, name);
    if (!std::isfinite(m.dissolve) || m.dissolve < 0 || m.dissolve > 1)
        fail(name, element + " d", "is not in [0, 1]");
    // d (or Tr, its complement) below 1: the material is blended, as glTF's alphaMode BLEND (over map_d's
    // MASK).
    if (m.dissolve < 1) {
        out.alpha = m.dissolve;
        out.alphaMode = AlphaMode::Blend;
    }
    return out;
}

// A read-only stream over text that is already in memory, so that tinyobjloader reads it without a copy.
struct TextStream : std::streambuf {
    explicit TextStream(std::string& text) { setg(text.data(), text.data(), text.data() + text.size()); }
};

bool isBlank(unsigned char c) {
    return c == ' ' || c == '\t';
}

// The statement a line starts with (`v`, `vn`, `f`, ...), after leading blanks.
std::string_view keywordOf(const unsigned char* first, const unsigned char* end) {
    const unsigned char* k = first;
    while (k < end && !isBlank(*k))
        ++k;
    return std::string_view(reinterpret_cast<const char*>(first), size_t(k - first));
}

// What one pass over the lines finds before tinyobjloader sees them: how many vertices each kind has, so that
// no face, count or index is one that tinyobjloader cannot take safely.
struct ObjScan {
    std::string name;
    size_t line = 0;
    size_t positions = 0, normals = 0, texCoords = 0;
    size_t triangles = 0; // after triangulation: a face of n corners makes n - 2

    [[noreturn]] void refuse(const std::string& problem) const {
        throw Error(name + ": line " + std::to_string(line) + ": " + problem);
    }
    void countVertex(size_t& count, const char* keyword) {
        if (++count > kMaxObjVertices)
            refuse("more than " + std::to_string(kMaxObjVertices) + " " + keyword +
                   " lines, phonglab's limit (three per triangle of its " +
                   std::to_string(kMaxSceneTriangles) + ")");
    }
    // tinyobjloader reads indices with atoi, undefined past INT_MAX: such an index is refused with its
    // digits as written, the range it had to be in beside them.
    void checkIndex(std::string_view part, const char* what, size_t count) const {
        if (part.empty()) return; // "1//3": no texture coordinate
        // atoi also skips \v and \f, which the split above does not: an index must start as a number.
        if (!(std::isdigit(static_cast<unsigned char>(part[0])) || part[0] == '-' || part[0] == '+'))
            refuse(std::string(what) + " index '" + std::string(part) + "' is not a number");
        size_t sign = part[0] == '-' || part[0] == '+' ? 1 : 0, end = sign;
        while (end < part.size() && std::isdigit(static_cast<unsigned char>(part[end])))
            ++end;
        std::string_view magnitude = part.substr(sign, end - sign);
        while (magnitude.size() > 1 && magnitude[0] == '0')
            magnitude.remove_prefix(1);
        if (magnitude.size() > 10 || (magnitude.size() == 10 && magnitude > "2147483647"))
            refuse(std::string(what) + " index " + std::string(part.substr(0, end)) + " is out of range 1.." +
                   std::to_string(count));
    }
    // An s statement: "off", or a group number that atoi can read.
    void checkSmoothingGroup(const unsigned char* at, const unsigned char* end) const {
        while (at < end && isBlank(*at))
            ++at;
        const unsigned char* token = at;
        while (at < end && !isBlank(*at))
            ++at;
        const std::string_view group(reinterpret_cast<const char*>(token), size_t(at - token));
        if (group.empty() || group == "off") return;
        checkIndex(group, "smoothing group", INT32_MAX);
    }
    // An f statement: its corners counted and each index checked.
    void checkFace(const unsigned char* at, const unsigned char* end) {
        size_t corners = 0;
        while (at < end) {
            while (at < end && isBlank(*at))
                ++at;
            const unsigned char* token = at;
            while (at < end && !isBlank(*at))
                ++at;
            if (token == at) break;
            ++corners;
            std::string_view t(reinterpret_cast<const char*>(token), size_t(at - token));
            static const char* const what[3] = {"vertex", "texture coordinate", "normal"};
            const size_t counts[3] = {positions, texCoords, normals};
            for (int part = 0; part < 3 && !t.empty(); ++part) {
                const size_t slash = t.find('/');
                checkIndex(t.substr(0, slash), what[part], counts[part]);
                t = slash == std::string_view::npos ? std::string_view() : t.substr(slash + 1);
            }
        }
        if (corners > kMaxObjFaceCorners)
            refuse("a face of " + std::to_string(corners) + " corners is over phonglab's limit of " +
                   std::to_string(kMaxObjFaceCorners));
        // tinyobjloader keeps every corner before phonglab sees one: a flood of faces is refused here.
        triangles += corners > 2 ? corners - 2 : 0;
        if (triangles > kMaxSceneTriangles)
            refuse("brings the scene past " + std::to_string(kMaxSceneTriangles) +
                   " triangles, phonglab's limit");
    }
};

// The text tinyobjloader reads: the file without its `vw` (skin weight) lines, which phonglab does not use
// and which tinyobjloader casts to int without a range check (undefined behaviour for 2.4e24, the OBJ
// fuzzer's find), and without `t` (tag) lines, each of which may make it allocate 24,576 values. Lines end
// at \n or \r, as tinyobjloader ends them (the fuzzer's second find); the separators are kept as they were.
std::string readableText(const std::string& name, const std::vector<unsigned char>& bytes,
                         std::vector<std::string>& warnings) {
    std::string text;
    text.reserve(bytes.size());
    bool droppedWeights = false, droppedTags = false, droppedLines = false;
    ObjScan scan{name};
    for (size_t start = 0; start < bytes.size();) {
        size_t end = start;
        while (end < bytes.size() && bytes[end] != '\n' && bytes[end] != '\r')
            ++end;
        ++scan.line;
        size_t first = start;
        while (first < end && isBlank(bytes[first]))
            ++first;
        const unsigned char* lineEnd = bytes.data() + end;
        const std::string_view keyword = keywordOf(bytes.data() + first, lineEnd);
        const unsigned char* rest = bytes.data() + first + keyword.size();
        bool keep = true;
        if (keyword == "vw")
            keep = false, droppedWeights = true;
        else if (keyword == "t")
            keep = false, droppedTags = true;
        else if (keyword == "l" || keyword == "p")
            keep = false, droppedLines = true; // not drawn, and tinyobjloader keeps a record per corner
        else if (keyword == "s")
            scan.checkSmoothingGroup(rest, lineEnd);
        else if (keyword == "v")
            scan.countVertex(scan.positions, "v");
        else if (keyword == "vn")
            scan.countVertex(scan.normals, "vn");
        else if (keyword == "vt")
            scan.countVertex(scan.texCoords, "vt");
        else if (keyword == "f")
            scan.checkFace(rest, lineEnd);
        if (keep) text.append(reinterpret_cast<const char*>(bytes.data()) + start, end - start);
        if (end < bytes.size()) text += char(bytes[end]);
        // tinyobjloader ends a line at \r\n as one: so does the count of lines.
        if (end + 1 < bytes.size() && bytes[end] == '\r' && bytes[end + 1] == '\n') text += '\n', ++end;
        start = end + 1;
    }
    if (droppedWeights) warnings.push_back(name + ": vw (skin weight) lines are ignored");
    if (droppedTags) warnings.push_back(name + ": t (tag) lines are ignored");
    if (droppedLines) warnings.push_back(name + ": lines and points are not drawn; they are skipped");
    return text;
}

glm::dvec3 vec3At(const std::vector<tinyobj::real_t>& values, size_t i) {
    return glm::dvec3(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
}

// Normals for the corners an OBJ gives none (docs/scenes.md, "OBJ and MTL"). Where the file has smoothing
// groups, a corner in group g gets the angle-weighted mean of the normals of group g's faces around its
// vertex, and a face in no group (`s off`) its own; a file with neither normals nor groups (the Utah teapot)
// is smoothed across edges whose faces meet at under kCreaseDegrees, so that a box keeps its edges. Each
// vertex's faces join the first of its clusters whose first face is within the crease, at most
// kMaxClusters of them: bounded work for a vertex that a million faces share.
constexpr double kCreaseDegrees = 60.0;
constexpr size_t kMaxClusters = 8;
constexpr uint32_t kFlat = UINT32_MAX;

struct GeneratedNormals {
    std::vector<glm::dvec3> sums;                     // per cluster: face normals times their angle there
    std::vector<std::vector<uint32_t>> cornerCluster; // per shape, per corner: its cluster, or kFlat
    glm::dvec3 at(size_t shape, size_t corner) const {
        const uint32_t k = cornerCluster[shape][corner];
        if (k == kFlat) return glm::dvec3(0.0);
        const double len = glm::length(sums[k]);
        return len > 0 && std::isfinite(len) ? sums[k] / len : glm::dvec3(0.0);
    }
};

GeneratedNormals generateNormals(const tinyobj::attrib_t& attrib,
                                 const std::vector<tinyobj::shape_t>& shapes) {
    GeneratedNormals g;
    bool grouped = false, anyMissing = false;
    for (const tinyobj::shape_t& shape : shapes) {
        for (unsigned id : shape.mesh.smoothing_group_ids)
            grouped = grouped || id != 0;
        for (const tinyobj::index_t& ix : shape.mesh.indices)
            anyMissing = anyMissing || ix.normal_index < 0;
    }
    const bool autoSmooth = !grouped && attrib.normals.empty();
    g.cornerCluster.resize(shapes.size());
    if (!anyMissing || (!grouped && !autoSmooth)) {
        for (size_t si = 0; si < shapes.size(); ++si)
            g.cornerCluster[si].assign(shapes[si].mesh.indices.size(), kFlat);
        return g;
    }
    const double creaseCos = std::cos(kCreaseDegrees * kRadiansPerDegree);
    std::vector<glm::dvec3> seeds;     // per cluster: its first face's unit normal
    std::vector<uint32_t> nextCluster; // per cluster: the vertex's next one
    std::vector<uint32_t> firstCluster(attrib.vertices.size() / 3, kFlat); // auto: per vertex
    std::unordered_map<uint64_t, uint32_t> byGroup; // grouped: (vertex, group) -> cluster
    for (size_t si = 0; si < shapes.size(); ++si) {
        const tinyobj::mesh_t& mesh = shapes[si].mesh;
        std::vector<uint32_t>& clusters = g.cornerCluster[si];
        clusters.assign(mesh.indices.size(), kFlat);
        for (size_t f = 0; 3 * f + 2 < mesh.indices.size(); ++f) {
            const unsigned group = f < mesh.smoothing_group_ids.size() ? mesh.smoothing_group_ids[f] : 0;
            if (grouped && group == 0) continue;
            glm::dvec3 p[3];
            bool inRange = true;
            for (int k = 0; k < 3; ++k) {
                const int v = mesh.indices[3 * f + size_t(k)].vertex_index;
                inRange = inRange && v >= 0 && size_t(v) < firstCluster.size();
                if (inRange)
                    p[k] = glm::dvec3(attrib.vertices[3 * size_t(v)], attrib.vertices[3 * size_t(v) + 1],
                                      attrib.vertices[3 * size_t(v) + 2]);
            }
            if (!inRange) continue; // the loader reports the index
            const glm::dvec3 cross = glm::cross(p[1] - p[0], p[2] - p[0]);
            const double len = glm::length(cross);
            if (!(len > 0) || !std::isfinite(len)) continue; // a degenerate face adds nothing and stays flat
            const glm::dvec3 unit = cross / len;
            for (int k = 0; k < 3; ++k) {
                const tinyobj::index_t& ix = mesh.indices[3 * f + size_t(k)];
                if (ix.normal_index >= 0) continue;
                // Weighted by the face's angle at the corner: how a polygon is split into triangles then
                // does not matter.
                const glm::dvec3 e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
                const double angle =
                    std::acos(std::clamp(glm::dot(e1, e2) / (glm::length(e1) * glm::length(e2)), -1.0, 1.0));
                const glm::dvec3 weighted = unit * (std::isfinite(angle) ? angle : 0.0);
                const uint32_t v = uint32_t(ix.vertex_index);
                uint32_t cluster = kFlat;
                if (grouped) {
                    auto [it, added] =
                        byGroup.try_emplace(uint64_t(v) << 32 | group, uint32_t(g.sums.size()));
                    if (added)
                        g.sums.push_back(glm::dvec3(0.0)), seeds.push_back(unit),
                            nextCluster.push_back(kFlat);
                    cluster = it->second;
                } else {
                    uint32_t* link = &firstCluster[v];
                    size_t count = 0;
                    uint32_t best = kFlat;
                    double bestCos = -2;
                    for (uint32_t c = *link; c != kFlat; link = &nextCluster[c], c = *link, ++count) {
                        const double cosine = glm::dot(seeds[c], unit);
                        if (cosine > bestCos) bestCos = cosine, best = c;
                        if (cosine >= creaseCos) {
                            cluster = c;
                            break;
                        }
                    }
                    if (cluster == kFlat && count >= kMaxClusters) cluster = best;
                    if (cluster == kFlat) {
                        cluster = *link = uint32_t(g.sums.size());
                        g.sums.push_back(glm::dvec3(0.0));
                        seeds.push_back(unit);
                        nextCluster.push_back(kFlat);
                    }
                }
                g.sums[cluster] += weighted;
                clusters[3 * f + size_t(k)] = cluster;
            }
        }
    }
    return g;
}

// What tinyobjloader reads of a file, every number checked finite.
struct ParsedObj {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn;
    bool colored = false; // v x y z r g b
};

ParsedObj parseObj(const std::string& name, std::vector<unsigned char> bytes, const std::string& sceneDir,
                   const std::string& root, std::vector<std::string>& warnings) {
    ConfinedMaterials reader;
    reader.name = name;
    reader.sceneDir = sceneDir;
    reader.root = root;
    reader.warnings = &warnings;
    ParsedObj obj;
    std::string err;
    std::string text = readableText(name, bytes, warnings);
    std::vector<unsigned char>().swap(bytes);
    TextStream buffer(text);
    std::istream stream(&buffer);
    bool ok = tinyobj::LoadObj(&obj.attrib, &obj.shapes, &obj.materials, &obj.warn, &err, &stream, &reader,
                               /*triangulate=*/true, /*default_vcols_fallback=*/false);
    std::string().swap(text);
    if (!reader.refused.empty()) throw Error(name + ": " + reader.refused);
    if (!ok || !err.empty()) {
        std::string first = err.substr(0, err.find('\n'));
        throw Error(name + ": " + (first.empty() ? "cannot be read as OBJ" : first));
    }
    const tinyobj::attrib_t& attrib = obj.attrib;
    for (size_t i = 0; i < attrib.vertices.size(); ++i)
        if (!std::isfinite(attrib.vertices[i])) fail(name, "v " + std::to_string(i / 3 + 1), "is not finite");
    for (size_t i = 0; i < attrib.normals.size(); ++i)
        if (!std::isfinite(attrib.normals[i])) fail(name, "vn " + std::to_string(i / 3 + 1), "is not finite");
    for (size_t i = 0; i < attrib.texcoords.size(); ++i) {
        if (!std::isfinite(attrib.texcoords[i]))
            fail(name, "vt " + std::to_string(i / 2 + 1), "is not finite");
        if (std::string problem = texCoordRangeProblem(attrib.texcoords[i]); !problem.empty())
            fail(name, "vt " + std::to_string(i / 2 + 1), problem);
    }
    obj.colored = attrib.colors.size() == attrib.vertices.size();
    for (size_t i = 0; obj.colored && i < attrib.colors.size(); ++i)
        if (!std::isfinite(attrib.colors[i]) || attrib.colors[i] < 0)
            fail(name, "v " + std::to_string(i / 3 + 1), "color is negative or not finite");
    return obj;
}

// A corner shares the scene vertex of every corner with the same v, normal (the file's vn or a generated
// one), vt and material; one that takes its face's normal is its own vertex.
struct CornerKey {
    uint32_t v, material;
    int64_t normal; // vn, or -2 - the generated normal's cluster
    int32_t texCoord;
    bool operator==(const CornerKey& o) const {
        return v == o.v && material == o.material && normal == o.normal && texCoord == o.texCoord;
    }
};
struct CornerHash {
    size_t operator()(const CornerKey& k) const {
        return std::hash<uint64_t>{}((uint64_t(k.v) << 32 | k.material) ^
                                     (uint64_t(k.normal) * 0x9E3779B97F4A7C15ull) ^
                                     (uint64_t(uint32_t(k.texCoord)) << 17));
    }
};

// vt number t + 1 through its material's map_Kd -o and -s, refused past kMaxTexCoord once transformed.
glm::dvec2 transformedTexCoord(const std::string& name, const tinyobj::attrib_t& attrib, size_t t,
                               const glm::dmat3& transform) {
    const glm::dvec2 uv(transform * glm::dvec3(attrib.texcoords[2 * t], attrib.texcoords[2 * t + 1], 1.0));
    for (int j = 0; j < 2; ++j)
        if (std::string problem = texCoordRangeProblem(uv[j]); !problem.empty())
            fail(name, "vt " + std::to_string(t + 1), "after map_Kd's -o and -s, " + problem);
    return uv;
}

} // namespace

Scene loadObj(const std::string& name, std::vector<unsigned char> bytes, const std::string& sceneDir,
              const std::string& root) {
    Scene scene;
    scene.path = name;
    ParsedObj obj = parseObj(name, std::move(bytes), sceneDir, root, scene.warnings);
    const tinyobj::attrib_t& attrib = obj.attrib;
    const std::vector<tinyobj::shape_t>& shapes = obj.shapes;
    const std::vector<tinyobj::material_t>& materials = obj.materials;
    const bool colored = obj.colored;
    const size_t vertexCount = attrib.vertices.size() / 3, normalCount = attrib.normals.size() / 3;

    ObjTextures textures(name, sceneDir, root, scene);
    std::vector<glm::dmat3> uvOf(materials.size() + 1, glm::dmat3(1.0)); // per material, the default's last
    for (size_t i = 0; i < materials.size(); ++i)
        scene.materials.push_back(material(name, materials[i], textures, uvOf[i], scene.warnings));
    textures.decodeAll();
    const uint32_t defaultIndex = uint32_t(scene.materials.size());
    scene.materials.push_back(defaultMaterial());
    bool textured = false;
    for (const Material& m : scene.materials)
        textured = textured || m.baseColorTexture >= 0 || m.emissiveTexture >= 0 || m.normalTexture >= 0 ||
                   m.specularTexture >= 0 || m.ambientTexture >= 0;
    const size_t texCoordCount = attrib.texcoords.size() / 2;
    const bool keepTexCoords = textured && texCoordCount > 0;

    std::unordered_map<CornerKey, uint32_t, CornerHash> sharedVertex;
    auto addVertex = [&](const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& c,
                         const glm::dvec2& uv) {
        scene.positions.push_back(p);
        scene.normals.push_back(n);
        scene.colors.push_back(c);
        if (keepTexCoords) scene.texCoords.push_back(uv);
        return uint32_t(scene.positions.size() - 1);
    };
    const GeneratedNormals generated = generateNormals(attrib, shapes);
    for (size_t shapeIndex = 0; shapeIndex < shapes.size(); ++shapeIndex) {
        const tinyobj::shape_t& shape = shapes[shapeIndex];
        const std::string element = "group '" + shape.name + "'";
        const tinyobj::mesh_t& mesh = shape.mesh;
        if (mesh.indices.size() != mesh.num_face_vertices.size() * 3)
            fail(name, element, "has a face tinyobjloader could not triangulate");
        if (mesh.indices.size() / 3 > kMaxSceneTriangles - scene.triangleCount())
            fail(name, element,
                 "brings the scene past " + std::to_string(kMaxSceneTriangles) +
                     " triangles, phonglab's limit");
        // One draw per run of faces with the same material, in the file's order.
        for (size_t f = 0; f < mesh.num_face_vertices.size();) {
            const int id = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
            const uint32_t materialIndex =
                id >= 0 && size_t(id) < materials.size() ? uint32_t(id) : defaultIndex;
            Draw draw;
            draw.material = materialIndex;
            draw.firstIndex = uint32_t(scene.indices.size());
            for (; f < mesh.num_face_vertices.size() &&
                   (f < mesh.material_ids.size() ? mesh.material_ids[f] : -1) == id;
                 ++f) {
                glm::dvec3 p[3], n[3], c[3];
                glm::dvec2 uv[3];
                for (int k = 0; k < 3; ++k) {
                    const tinyobj::index_t& ix = mesh.indices[3 * f + size_t(k)];
                    auto outOfRange = [&](const char* what, int index, size_t count) {
                        fail(name, element + " face " + std::to_string(f + 1),
                             std::string(what) + " index " + std::to_string(int64_t(index) + 1) +
                                 " is out of range 1.." + std::to_string(count));
                    };
                    if (ix.vertex_index < 0 || size_t(ix.vertex_index) >= vertexCount)
                        outOfRange("vertex", ix.vertex_index, vertexCount);
                    if (ix.normal_index < -1 ||
                        (ix.normal_index >= 0 && size_t(ix.normal_index) >= normalCount))
                        outOfRange("normal", ix.normal_index, normalCount);
                    if (ix.texcoord_index < -1 ||
                        (ix.texcoord_index >= 0 && size_t(ix.texcoord_index) >= texCoordCount))
                        outOfRange("texture coordinate", ix.texcoord_index, texCoordCount);
                    p[k] = vec3At(attrib.vertices, size_t(ix.vertex_index));
                    n[k] = ix.normal_index >= 0 ? vec3At(attrib.normals, size_t(ix.normal_index))
                                                : glm::dvec3(0.0);
                    c[k] = colored ? vec3At(attrib.colors, size_t(ix.vertex_index)) : glm::dvec3(1.0);
                    uv[k] = ix.texcoord_index >= 0
                                ? transformedTexCoord(name, attrib, size_t(ix.texcoord_index),
                                                      uvOf[materialIndex])
                                : glm::dvec2(0.0);
                }
                glm::dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
                double faceLen = glm::length(face);
                face = faceLen > 0 && std::isfinite(faceLen) ? face / faceLen : glm::dvec3(0.0, 0.0, 1.0);
                scene.faceNormals.push_back(face);
                for (int k = 0; k < 3; ++k) {
                    const tinyobj::index_t& ix = mesh.indices[3 * f + size_t(k)];
                    CornerKey key{uint32_t(ix.vertex_index), materialIndex, ix.normal_index,
                                  ix.texcoord_index};
                    glm::dvec3 normal;
                    if (ix.normal_index >= 0) {
                        const double len = glm::length(n[k]);
                        normal = len > 1e-12 ? n[k] / len : glm::dvec3(0.0);
                    } else {
                        const uint32_t cluster = generated.cornerCluster[shapeIndex][3 * f + size_t(k)];
                        if (cluster == kFlat) { // as glTF does without NORMAL
                            scene.indices.push_back(addVertex(p[k], face, c[k], uv[k]));
                            continue;
                        }
                        key.normal = -2 - int64_t(cluster);
                        normal = generated.at(shapeIndex, 3 * f + size_t(k));
                    }
                    auto [it, added] = sharedVertex.try_emplace(key, 0);
                    if (added) it->second = addVertex(p[k], normal, c[k], uv[k]);
                    scene.indices.push_back(it->second);
                }
            }
            draw.indexCount = uint32_t(scene.indices.size()) - draw.firstIndex;
            if (draw.indexCount > 0) scene.draws.push_back(draw);
        }
    }
    if (!obj.warn.empty()) {
        std::string first = obj.warn.substr(0, obj.warn.find('\n'));
        if (first.rfind("Material file", 0) != 0) scene.warnings.push_back(name + ": " + first);
    }
    return scene;
}

} // namespace pl
