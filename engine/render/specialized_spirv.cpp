#include "render/specialized_spirv.h"

#include "core/error.h"
#include "core/output_files.h"
#include "core/untrusted_file.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace pl {
namespace {

constexpr char kMagic[8] = {'P', 'L', 'S', 'P', 'I', 'R', 'V', '2'};
constexpr uint32_t kSpirvMagic = 0x07230203;
constexpr uint64_t kMaxFileBytes = uint64_t(4) << 20; // the largest specialized module is under 64 KiB

// A file: this header, then the module's words.
struct FileHeader {
    char magic[8];
    uint64_t key;       // the module's and the constants' (moduleKey)
    uint64_t wordsHash; // the words that follow
    uint64_t wordCount;
};

// FNV-1a, 64 bits: a name for the bytes that is the same in every process and build.
struct Fnv1a {
    uint64_t h = 0xcbf29ce484222325ull;
    void add(const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i)
            h = (h ^ p[i]) * 0x100000001b3ull;
    }
};

// The key and the words after it: a file copied from another key, its header's key rewritten, fails this.
uint64_t wordsHash(uint64_t key, const uint32_t* words, size_t count) {
    Fnv1a f;
    f.add(&key, sizeof key);
    f.add(words, count * sizeof(uint32_t));
    return f.h;
}

// A module's entry points (execution model and name, the words of OpEntryPoint before its interface list):
// a specialized module keeps its source's, so a module of another stage under the key is refused.
std::vector<std::vector<uint32_t>> entryPoints(const std::vector<uint32_t>& spirv) {
    std::vector<std::vector<uint32_t>> points;
    constexpr uint32_t kOpEntryPoint = 15, kOpFunction = 54;
    for (size_t i = 5; i < spirv.size();) {
        const uint32_t count = spirv[i] >> 16, opcode = spirv[i] & 0xffff;
        if (count == 0 || count > spirv.size() - i || opcode == kOpFunction) break;
        if (opcode == kOpEntryPoint && count >= 4) {
            std::vector<uint32_t> point{spirv[i + 1]};
            // the name: literal words up to and including the one that ends in a NUL byte
            for (size_t w = i + 3; w < i + count; ++w) {
                point.push_back(spirv[w]);
                const uint32_t v = spirv[w];
                if ((v & 0xffu) == 0 || (v & 0xff00u) == 0 || (v & 0xff0000u) == 0 || (v & 0xff000000u) == 0)
                    break;
            }
            points.push_back(std::move(point));
        }
        i += count;
    }
    return points;
}

uint64_t moduleKey(const std::vector<uint32_t>& spirv, const std::vector<SpecConstantValue>& values) {
    Fnv1a f;
    f.add(kMagic, sizeof kMagic); // a new file format names every module anew
    const char* version = spirvSpecializerVersion();
    f.add(version, std::strlen(version) + 1);
    f.add(spirv.data(), spirv.size() * sizeof(uint32_t));
    for (const SpecConstantValue& v : values) {
        f.add(&v.id, sizeof v.id);
        f.add(&v.bits, sizeof v.bits);
    }
    return f.h;
}

std::string pathFor(const std::string& dir, uint64_t key) {
    char name[32];
    std::snprintf(name, sizeof name, "%016llx.spv", static_cast<unsigned long long>(key));
    return (std::filesystem::path(dir) / name).string();
}

// The module a file holds, or empty with `problem` set: whole, for its key, of its source's stage, and valid
// SPIR-V for Vulkan 1.3 (a module that passes a checksum anyone can recompute reaches no driver unvalidated).
std::vector<uint32_t> readModule(const std::string& path, uint64_t key, const std::vector<uint32_t>& source,
                                 std::string& problem) {
    std::vector<unsigned char> bytes = readUntrustedFile(path, kMaxFileBytes, true);
    FileHeader h{};
    if (bytes.size() < sizeof h) return problem = "shorter than its header", std::vector<uint32_t>{};
    std::memcpy(&h, bytes.data(), sizeof h);
    if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0)
        return problem = "not a specialized SPIR-V file", std::vector<uint32_t>{};
    if (h.key != key) return problem = "holds another module", std::vector<uint32_t>{};
    const uint64_t payload = bytes.size() - sizeof h;
    if (h.wordCount == 0 || payload % 4 != 0 || h.wordCount != payload / 4)
        return problem = "its length does not match its header", std::vector<uint32_t>{};
    std::vector<uint32_t> words(size_t(h.wordCount));
    std::memcpy(words.data(), bytes.data() + sizeof h, size_t(payload));
    if (wordsHash(key, words.data(), words.size()) != h.wordsHash || words[0] != kSpirvMagic)
        return problem = "its words are damaged", std::vector<uint32_t>{};
    if (std::string why; !validSpirv(words, why))
        return problem = "is not valid SPIR-V (" + why + ")", std::vector<uint32_t>{};
    if (entryPoints(words) != entryPoints(source))
        return problem = "holds a module of another stage", std::vector<uint32_t>{};
    return words;
}

// Removes the oldest files past the cap, never `written` (the file just written). A modification time
// phonglab did not set, one later than now, counts as the oldest: future-dated files cannot make every new
// module go first. Races with another process pruning cost at most a rebuild.
void prune(const std::string& dir, const std::filesystem::path& written) {
    std::error_code ec;
    const auto now = std::filesystem::file_time_type::clock::now();
    std::vector<std::pair<std::filesystem::file_time_type, std::filesystem::path>> files;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        if (e.path().extension() != ".spv" || !e.is_regular_file(ec) || e.path() == written) continue;
        std::error_code timeError;
        auto time = e.last_write_time(timeError);
        if (timeError || time > now) time = std::filesystem::file_time_type::min();
        files.push_back({time, e.path()});
    }
    if (files.size() < kMaxSpecializedSpirvFiles) return;
    std::sort(files.begin(), files.end());
    for (size_t i = 0; i + kMaxSpecializedSpirvFiles <= files.size(); ++i)
        std::filesystem::remove(files[i].second, ec);
}

void writeModule(const std::string& dir, const std::string& path, uint64_t key,
                 const std::vector<uint32_t>& words) {
    FileHeader h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.key = key;
    h.wordsHash = wordsHash(key, words.data(), words.size());
    h.wordCount = words.size();
    OutputFile file{path, std::vector<unsigned char>(sizeof h + words.size() * 4)};
    std::memcpy(file.bytes.data(), &h, sizeof h);
    std::memcpy(file.bytes.data() + sizeof h, words.data(), words.size() * 4);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    try {
        writeFilesAtomically({file});
    } catch (const Error&) {
        return; // a folder that cannot be written only costs the specialization again next time
    }
    prune(dir, path);
}

} // namespace

void adoptSpecializedSpirv(SpecializedSpirvCache& into, SpecializedSpirvCache&& from) {
    while (!from.modules.empty()) {
        auto node = from.modules.extract(from.modules.begin());
        const uint64_t key = node.key();
        if (!into.modules.insert(std::move(node)).inserted) continue; // `into`'s: the same words either way
        if (const auto file = from.readFrom.find(key); file != from.readFrom.end()) {
            into.readFrom[key] = file->second;
            ++into.read;
        } else {
            ++into.built;
        }
    }
    from = {};
}

bool dropReadSpecializedSpirv(SpecializedSpirvCache& cache, const std::vector<uint32_t>& spirv,
                              const std::vector<SpecConstantValue>& values, const std::string& failure) {
    const uint64_t key = moduleKey(spirv, values);
    const auto it = cache.readFrom.find(key);
    if (it == cache.readFrom.end()) return false;
    std::error_code ec;
    std::filesystem::remove(it->second, ec);
    warn(it->second + ": the driver refused a pipeline made with it (" + failure + "); it is rebuilt");
    cache.readFrom.erase(it);
    cache.modules.erase(key);
    return true;
}

std::string specializedSpirvPath(const SpecializedSpirvCache& cache, const std::vector<uint32_t>& spirv,
                                 const std::vector<SpecConstantValue>& values) {
    return cache.dir.empty() ? std::string() : pathFor(cache.dir, moduleKey(spirv, values));
}

const std::vector<uint32_t>& specializedSpirv(SpecializedSpirvCache& cache,
                                              const std::vector<uint32_t>& spirv,
                                              const std::vector<SpecConstantValue>& values) {
    const uint64_t key = moduleKey(spirv, values);
    if (auto it = cache.modules.find(key); it != cache.modules.end()) return it->second;
    const std::string path = cache.dir.empty() ? std::string() : pathFor(cache.dir, key);
    std::error_code ec;
    if (!path.empty() && std::filesystem::exists(std::filesystem::symlink_status(path, ec))) {
        std::string problem;
        try {
            std::vector<uint32_t> words = readModule(path, key, spirv, problem);
            if (!words.empty()) {
                ++cache.read;
                cache.readFrom[key] = path;
                return cache.modules[key] = std::move(words);
            }
            warn(path + ": " + problem + "; it is rebuilt");
        } catch (const Error& e) {
            warn(std::string(e.what()) + "; it is rebuilt");
        }
    }
    std::vector<uint32_t> words = specializeSpirv(spirv, values);
    // Checked here, before the driver or the folder sees it, and again whenever its file is read
    // (readModule; docs/security.md).
    if (std::string why; !validSpirv(words, why)) throw Error("specialized SPIR-V is not valid: " + why);
    ++cache.built;
    if (!path.empty()) writeModule(cache.dir, path, key, words);
    return cache.modules[key] = std::move(words);
}

} // namespace pl
