#include "scene/gltf_source.h"
#include "core/error.h"
#include "core/untrusted_file.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <unordered_map>
#include <map>
#include <set>

namespace pl {
namespace {

[[noreturn]] void fail(const GltfInput& in, const std::string& element, const std::string& problem) {
    throw Error(in.name + ": " + element + ": " + problem);
}

uint32_t le32(const unsigned char* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// The JSON chunk of a GLB container, after checking that the header's sizes fit the bytes present.
std::pair<const char*, size_t> glbJson(const GltfInput& in, const unsigned char* data, size_t size) {
    if (size < 20)
        fail(in, "GLB header", "the file is " + std::to_string(size) + " bytes, shorter than a header");
    uint32_t version = le32(data + 4), length = le32(data + 8), jsonLength = le32(data + 12);
    if (version != 2) fail(in, "GLB header", "version " + std::to_string(version) + " is not 2");
    if (length > size)
        fail(in, "GLB header",
             "declares " + std::to_string(length) + " bytes, the file has " + std::to_string(size));
    if (le32(data + 16) != 0x4E4F534A) fail(in, "GLB chunk 0", "is not the JSON chunk");
    if (uint64_t(jsonLength) + 20 > length)
        fail(in, "GLB chunk 0",
             "declares " + std::to_string(jsonLength) + " bytes, past the end of the file");
    return {reinterpret_cast<const char*>(data + 20), jsonLength};
}

// External files a scene names, resolved before tinygltf sees them; tinygltf's file callbacks then open these
// and nothing else, so its own look-ups (including its fallback to the current folder) find nothing more.
struct AllowedFiles {
    std::set<std::string> paths;
    std::map<size_t, std::string> images; // image index -> its resolved file, for images in files
    // Buffers embedded as base64, decoded here (embeddedBuffer) and handed to tinygltf as the file
    // "phonglab-embedded:N", a name no file of the scene can have (a URI with a scheme is refused).
    std::map<std::string, std::vector<unsigned char>> embedded;
};

bool isDataUri(const std::string& uri) {
    return uri.rfind("data:", 0) == 0;
}

// The bytes of base64 text that is exactly that: groups of four of the 64 symbols, '=' padding only at
// the end. False for anything else, which tinygltf then reads and judges as before.
bool decodeBase64Strictly(std::string_view text, std::vector<unsigned char>& out) {
    static const std::array<int8_t, 256> value = [] {
        std::array<int8_t, 256> v{};
        v.fill(-1);
        const char* symbols = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        for (int i = 0; i < 64; ++i)
            v[static_cast<unsigned char>(symbols[i])] = int8_t(i);
        return v;
    }();
    if (text.size() % 4 != 0) return false;
    size_t padding = 0;
    while (padding < 2 && padding < text.size() && text[text.size() - 1 - padding] == '=')
        ++padding;
    out.clear();
    out.reserve(text.size() / 4 * 3);
    for (size_t i = 0; i < text.size(); i += 4) {
        uint32_t group = 0;
        for (size_t k = 0; k < 4; ++k) {
            const bool pad = i + k >= text.size() - padding;
            const int8_t v = pad ? 0 : value[static_cast<unsigned char>(text[i + k])];
            if (v < 0) return false;
            group = group << 6 | uint32_t(v);
        }
        out.push_back(uint8_t(group >> 16));
        if (i + 4 < text.size() || padding < 2) out.push_back(uint8_t(group >> 8));
        if (i + 4 < text.size() || padding < 1) out.push_back(uint8_t(group));
    }
    return true;
}

// The text's string tokens that start with "data: and hold no escape, by their contents, each with where its
// opening quote lies (npos for contents that appear more than once): one pass, whatever the file holds.
std::unordered_map<std::string_view, size_t> dataUriStrings(std::string_view text) {
    std::unordered_map<std::string_view, size_t> out;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '"') continue;
        const size_t open = i;
        bool escaped = false;
        for (++i; i < text.size() && text[i] != '"'; ++i)
            if (text[i] == '\\') escaped = true, ++i; // the escaped character cannot end the string
        if (i >= text.size()) break;
        const std::string_view contents = text.substr(open + 1, i - open - 1);
        if (escaped || contents.rfind("data:", 0) != 0) continue;
        auto [it, added] = out.try_emplace(contents, open);
        if (!added) it->second = std::string_view::npos;
    }
    return out;
}

// tinygltf decodes base64 one symbol at a time through a string search, and its parser copies the string
// again: lab08's 280 KB buffer took 9 ms of its 22 ms load. A buffer whose data URI is plain base64 of
// exactly its byteLength, written once in the text and without escapes, is decoded here instead; the text
// tinygltf reads names it as the embedded file "phonglab-embedded:N" (`splices`: where, and how long).
void embedBuffer(const nlohmann::json& buffer, size_t index, const std::string& uri,
                 const std::unordered_map<std::string_view, size_t>& strings, AllowedFiles& allowed,
                 std::map<size_t, std::pair<size_t, std::string>>& splices) {
    static const char* const kPrefixes[] = {"data:application/octet-stream;base64,",
                                            "data:application/gltf-buffer;base64,"};
    auto length = buffer.find("byteLength");
    if (length == buffer.end() || !length->is_number_unsigned()) return;
    auto at = strings.find(uri);
    if (at == strings.end() || at->second == std::string_view::npos) return;
    for (const char* prefix : kPrefixes) {
        const size_t n = std::strlen(prefix);
        if (uri.compare(0, n, prefix) != 0) continue;
        std::vector<unsigned char> bytes;
        if (!decodeBase64Strictly(std::string_view(uri).substr(n), bytes) ||
            bytes.size() != length->get<uint64_t>())
            return;
        const std::string name = "phonglab-embedded:" + std::to_string(index);
        splices[at->second] = {uri.size() + 2, "\"" + name + "\""};
        allowed.embedded[name] = std::move(bytes);
        return;
    }
}

// The embedded file tinygltf asks for by its path (the scene's folder, '/', the name), if it is one.
std::vector<unsigned char>* embeddedFile(const std::string& path, AllowedFiles& allowed) {
    const size_t slash = path.rfind('/');
    auto it = allowed.embedded.find(slash == std::string::npos ? path : path.substr(slash + 1));
    return it == allowed.embedded.end() ? nullptr : &it->second;
}

// With `splices`, the embedded buffers phonglab decodes itself (embedBuffer) and where the text names them.
void resolveExternalFiles(const GltfInput& in, const char* text, size_t size, AllowedFiles& allowed,
                          std::map<size_t, std::pair<size_t, std::string>>* splices) {
    using nlohmann::json;
    // Keep only the top level's "buffers" and "images": the URIs are all this pass needs.
    json::parser_callback_t keep = [](int depth, json::parse_event_t event, json& parsed) {
        if (depth == 1 && event == json::parse_event_t::key) return parsed == "buffers" || parsed == "images";
        return true;
    };
    json doc;
    try {
        doc = json::parse(text, text + size, keep);
    } catch (const json::parse_error& e) {
        fail(in, "JSON", "is not valid JSON (syntax error at byte " + std::to_string(e.byte) + ")");
    } catch (
        const json::exception&) { // out_of_range: a number past a double's range (the fuzzer's first find)
        fail(in, "JSON", "holds a number outside the range of a double");
    }
    if (!doc.is_object()) fail(in, "JSON", "the top level is not an object");
    std::unordered_map<std::string_view, size_t> strings; // found on the first data URI
    for (const char* kind : {"buffers", "images"}) {
        auto list = doc.find(kind);
        if (list == doc.end() || !list->is_array()) continue;
        for (size_t i = 0; i < list->size(); ++i) {
            const json& item = (*list)[i];
            if (!item.is_object()) continue;
            auto uri = item.find("uri");
            if (uri == item.end() || !uri->is_string()) continue;
            const std::string& written = uri->get_ref<const std::string&>();
            if (isDataUri(written)) {
                if (splices && std::string(kind) == "buffers") {
                    if (strings.empty()) strings = dataUriStrings(std::string_view(text, size));
                    embedBuffer(item, i, written, strings, allowed, *splices);
                }
                continue;
            }
            std::string element = std::string(kind) + "[" + std::to_string(i) + "].uri";
            std::string decoded, problem;
            if (!percentDecode(written, decoded))
                fail(in, element, "'" + written + "' has a malformed percent escape");
            std::string path = resolveInside(in.root, in.sceneDir, decoded, problem);
            if (!problem.empty()) fail(in, element, "'" + written + "' " + problem);
            allowed.paths.insert(path);
            if (std::string(kind) == "images") allowed.images[i] = path;
        }
    }
}

std::string canonicalOrEmpty(const std::string& path) {
    std::error_code ec;
    std::filesystem::path p = std::filesystem::canonical(path, ec);
    return ec ? std::string() : p.string();
}

bool fileExists(const std::string& path, void* user) {
    AllowedFiles& allowed = *static_cast<AllowedFiles*>(user);
    return embeddedFile(path, allowed) || allowed.paths.count(canonicalOrEmpty(path)) > 0;
}

std::string expandFilePath(const std::string& path, void*) {
    return path; // never the shell's word expansion that tinygltf would otherwise run
}

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    if (std::vector<unsigned char>* bytes = embeddedFile(path, *static_cast<AllowedFiles*>(user))) {
        *out = std::move(*bytes); // read once
        return true;
    }
    std::string real = canonicalOrEmpty(path);
    if (!static_cast<AllowedFiles*>(user)->paths.count(real)) {
        if (err) *err += "not an allowed file";
        return false;
    }
    try {
        *out = readUntrustedFile(real);
        return true;
    } catch (const Error& e) {
        if (err) *err += e.what();
        return false;
    }
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "phonglab never writes glTF";
    return false;
}

// Embedded images (data URIs, buffer views) are kept encoded, as their bytes: phonglab decodes them itself,
// with its own checks (engine/scene/texture.cpp). tinygltf's own decoder is compiled out.
bool keepImageEncoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
    if (size < 0) return false;
    image->image.assign(bytes, bytes + size);
    image->width = image->height = -1; // encoded
    return true;
}

// tinygltf keeps every JSON integer as an int (its Value, and each index, texCoord and enum it reads), so
// 4294967297 reads as 1 and 4294967295 as -1. Every integer outside int is refused here, as written, naming
// its element, except where tinygltf keeps a size_t (an accessor's, bufferView's or buffer's byteLength,
// byteOffset, byteStride and count).
struct IntegerRange : nlohmann::json_sax<nlohmann::json> {
    struct Level {
        std::string name;
        long long index; // the next element's, in an array; -1 in an object
    };
    std::vector<Level> levels;
    std::string lastKey, element, written;

    std::string here() const {
        std::string path;
        for (const Level& l : levels)
            path += l.name;
        return path;
    }
    // The name the value about to be read has, appended to the path.
    std::string nextName() {
        if (levels.empty()) return {};
        Level& l = levels.back();
        if (l.index >= 0) return "[" + std::to_string(l.index++) + "]";
        return (levels.size() > 1 ? "." : "") + lastKey;
    }
    bool value() {
        nextName();
        return true;
    }
    bool integer(bool outside, std::string text) {
        const std::string name = nextName();
        // an accessor's, a bufferView's or a buffer's own sizes (not a sparse accessor's, which are ints)
        const bool sized = levels.size() == 3 && levels[2].index < 0 &&
                           (levels[1].name == "accessors" || levels[1].name == "bufferViews" ||
                            levels[1].name == "buffers") &&
                           (lastKey == "byteLength" || lastKey == "byteOffset" || lastKey == "byteStride" ||
                            lastKey == "count");
        if (!outside || sized) return true;
        element = here() + name;
        written = std::move(text);
        return false;
    }
    bool null() override { return value(); }
    bool boolean(bool) override { return value(); }
    bool number_integer(number_integer_t v) override {
        return integer(v < INT32_MIN || v > INT32_MAX, std::to_string(v));
    }
    bool number_unsigned(number_unsigned_t v) override { return integer(v > INT32_MAX, std::to_string(v)); }
    bool number_float(number_float_t, const string_t&) override { return value(); }
    bool string(string_t&) override { return value(); }
    bool binary(binary_t&) override { return value(); }
    bool start_object(std::size_t) override {
        const std::string name = nextName();
        levels.push_back({name, -1});
        return true;
    }
    bool key(string_t& k) override {
        lastKey = k;
        return true;
    }
    bool end_object() override {
        levels.pop_back();
        return true;
    }
    bool start_array(std::size_t) override {
        const std::string name = nextName();
        levels.push_back({name, 0});
        return true;
    }
    bool end_array() override {
        levels.pop_back();
        return true;
    }
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
        return false; // tinygltf reports it, with its offset
    }
};

void checkIntegers(const GltfInput& in, const char* json, size_t size) {
    IntegerRange sax;
    nlohmann::json::sax_parse(json, json + size, &sax, nlohmann::json::input_format_t::json, false);
    if (!sax.element.empty())
        fail(in, sax.element,
             sax.written + " is not in the range of a 32-bit integer (-2147483648 to 2147483647)");
}

[[noreturn]] void parseFailure(const GltfInput& in, const std::string& err) {
    std::string first = err.substr(0, err.find('\n'));
    while (!first.empty() && (first.back() == '\r' || first.back() == ' '))
        first.pop_back();
    throw Error(in.name + ": " + (first.empty() ? "cannot be read as glTF" : first));
}

} // namespace

int jsonDepth(const char* text, size_t size, int limit) {
    int depth = 0, deepest = 0;
    bool inString = false;
    for (size_t i = 0; i < size; ++i) {
        char c = text[i];
        if (inString) {
            if (c == '\\')
                ++i; // the escaped character cannot end the string
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > deepest && (deepest = depth) > limit) return deepest;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return deepest;
}

tinygltf::Model parseGltf(const GltfInput& in, const unsigned char* data, size_t size) {
    if (size > kMaxInputFileBytes) fail(in, "file", "is over the limit of 1 GiB");
    const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    auto [json, jsonSize] = binary
                                ? glbJson(in, data, size)
                                : std::pair<const char*, size_t>{reinterpret_cast<const char*>(data), size};
    if (jsonDepth(json, jsonSize, kMaxJsonDepth) > kMaxJsonDepth)
        fail(in, "JSON", "nests arrays and objects deeper than " + std::to_string(kMaxJsonDepth) + " levels");

    AllowedFiles allowed;
    // A .gltf's embedded buffers out of the text tinygltf reads (a GLB's buffer is its BIN chunk); the text
    // is copied only where there is one.
    std::map<size_t, std::pair<size_t, std::string>> splices; // offset -> (length, replacement)
    resolveExternalFiles(in, json, jsonSize, allowed, binary ? nullptr : &splices);
    std::string spliced;
    if (!splices.empty()) {
        size_t from = 0;
        for (const auto& [at, replacement] : splices) {
            spliced.append(json + from, at - from).append(replacement.second);
            from = at + replacement.first;
        }
        spliced.append(json + from, jsonSize - from);
        json = spliced.data();
        jsonSize = spliced.size();
    }

    checkIntegers(in, json, jsonSize);

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keepImageEncoded, nullptr);
    tinygltf::FsCallbacks fs{fileExists, expandFilePath, readWholeFile, writeWholeFile, &allowed};
    loader.SetFsCallbacks(fs);
    tinygltf::Model model;
    std::string err, warn;
    bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, unsigned(size), in.sceneDir)
                     : loader.LoadASCIIFromString(&model, &err, &warn, json, unsigned(jsonSize), in.sceneDir);
    if (!ok) parseFailure(in, err);
    // Images in files, which tinygltf does not open (TINYGLTF_NO_EXTERNAL_IMAGE): their bytes, from the file
    // the first pass resolved inside the allowed folder.
    for (auto& [index, path] : allowed.images)
        if (index < model.images.size() && model.images[index].image.empty()) {
            try {
                model.images[index].image = readUntrustedFile(path);
            } catch (const Error& e) {
                fail(in, "images[" + std::to_string(index) + "].uri", e.what());
            }
            model.images[index].width = model.images[index].height = -1;
        }
    return model;
}

} // namespace pl
