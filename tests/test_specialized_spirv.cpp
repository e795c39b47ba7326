// Specialized SPIR-V (engine/render/specialized_spirv.h): the constants compiled out before the driver sees
// the module, and the folder that keeps each module treated as input someone else may have damaged.
#include "helpers.h"
#include "../shaders/shared_types.h"
#include "render/effects.h"
#include "render/pipelines.h"
#include "render/renderer.h"
#include "render/specialized_spirv.h"
#include "scene/load_scene.h"
#include "shaderc/shader_variants.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>

namespace {

using namespace pl;

std::vector<uint32_t> embedded(ShaderStage stage) {
    const EmbeddedSpirv* m = findEmbeddedSpirv(shaderModuleName(ShaderKey{stage}));
    EXPECT_NE(m, nullptr);
    return m ? std::vector<uint32_t>(m->words, m->words + m->wordCount) : std::vector<uint32_t>{};
}

// The constants a render of lab08 specializes its pipeline with.
std::vector<SpecConstantValue> lab08Values() {
    Scene scene = loadScene(test::sourcePath("scenes/lab08.gltf"));
    return specConstantValues(pipelineKey(FrameSettings{}, effectsOf(scene), Interp::Smooth));
}

struct Census {
    size_t specConstants = 0, specIds = 0;
};
Census census(const std::vector<uint32_t>& spirv) {
    constexpr uint32_t kOpDecorate = 71, kSpecId = 1, kOpSpecConstantTrue = 48, kOpSpecConstantOp = 52;
    Census c;
    for (size_t i = 5; i < spirv.size();) {
        const uint32_t words = spirv[i] >> 16, op = spirv[i] & 0xFFFF;
        if (words == 0 || i + words > spirv.size()) {
            ADD_FAILURE() << "malformed instruction at word " << i;
            break;
        }
        c.specConstants += op >= kOpSpecConstantTrue && op <= kOpSpecConstantOp;
        c.specIds += op == kOpDecorate && words >= 3 && spirv[i + 2] == kSpecId;
        i += words;
    }
    return c;
}

TEST(SpecializedSpirv, ConstantsAreCompiledOutAndWhatTheyTurnOffIsGone) {
    const std::vector<uint32_t> uber = embedded(ShaderStage::Fragment);
    ASSERT_GT(census(uber).specIds, 0u);
    const std::vector<SpecConstantValue> values = lab08Values();
    const std::vector<uint32_t> lab = specializeSpirv(uber, values);
    std::string problem;
    EXPECT_TRUE(validSpirv(lab, problem)) << problem;
    EXPECT_EQ(census(lab).specConstants, 0u);
    EXPECT_EQ(census(lab).specIds, 0u);
    // The lab's five effects of twenty: most of the uber-shader is gone.
    EXPECT_LT(lab.size() * 2, uber.size()) << lab.size() << " of " << uber.size() << " words";
    // Every effect on keeps much more: what goes is what the constants turn off, not code at large.
    std::vector<SpecConstantValue> all = values;
    for (SpecConstantValue& v : all)
        if (v.id == PL_CONSTANT_EFFECTS) v.bits = PL_EFFECT_ALL;
    EXPECT_GT(specializeSpirv(uber, all).size(), lab.size() * 3 / 2);
    // The same input gives the same words: a kept module is the one this build would make.
    EXPECT_EQ(specializeSpirv(uber, values), lab);
}

class SpecializedSpirvFolder : public ::testing::Test {
  protected:
    void SetUp() override {
        // A folder per test: ctest runs them at once.
        dir = test::tempDir(std::string("specialized-spirv-") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        spirv = embedded(ShaderStage::Fragment);
        values = lab08Values();
        SpecializedSpirvCache first{dir.string()};
        clean = specializedSpirv(first, spirv, values);
        path = specializedSpirvPath(first, spirv, values);
        ASSERT_EQ(first.built, 1u);
        ASSERT_TRUE(std::filesystem::is_regular_file(path));
    }
    // A process's first use of the module: read, or rebuilt with its warning.
    std::vector<uint32_t> again(SpecializedSpirvCache& cache, std::string& warnings) {
        ::testing::internal::CaptureStderr();
        std::vector<uint32_t> words = specializedSpirv(cache, spirv, values);
        warnings = ::testing::internal::GetCapturedStderr();
        return words;
    }
    std::filesystem::path dir;
    std::string path;
    std::vector<uint32_t> spirv, clean;
    std::vector<SpecConstantValue> values;
};

TEST_F(SpecializedSpirvFolder, AnotherProcessReadsTheModuleInsteadOfBuildingIt) {
    SpecializedSpirvCache next{dir.string()};
    std::string warnings;
    EXPECT_EQ(again(next, warnings), clean);
    EXPECT_EQ(next.read, 1u);
    EXPECT_EQ(next.built, 0u);
    EXPECT_EQ(warnings, "");
    // Within a process the module is specialized or read once.
    specializedSpirv(next, spirv, values);
    EXPECT_EQ(next.read + next.built, 1u);
    // Other constants are another module, in a file of its own.
    std::vector<SpecConstantValue> other = values;
    other[0].bits ^= 1;
    EXPECT_NE(specializedSpirvPath(next, spirv, other), path);
}

// What render's load thread specializes ahead (docs/specialization.md, "Ahead of the frame") is what its
// frame needs: both modules of the frame's key, handed over in memory and kept in the folder, where the
// next process reads them and builds none again.
TEST(SpecializedSpirv, TheModulesSpecializedAheadAreTheOnesTheFrameReads) {
    const std::filesystem::path dir = test::tempDir("spirv-ahead");
    Scene scene = loadScene(test::sourcePath("scenes/lab08.gltf"));
    FrameSettings settings;
    settings.ids = false; // render at a fixed exposure
    RendererOptions options;
    options.pipelineCachePath = (dir / "pipelines.bin").string();
    PreparedRenderer prepared = prepareRenderer(scene, settings, options);
    EXPECT_TRUE(prepared.meshPassesDone);
    EXPECT_EQ(prepared.spirv.built, 2u);
    const PipelineKey key = pipelineKey(settings, effectsOf(scene), Interp::Smooth);
    SpecializedSpirvCache handedOver;
    adoptSpecializedSpirv(handedOver, std::move(prepared.spirv));
    SpecializedSpirvCache nextProcess{(dir / "spirv").string()};
    for (ShaderStage stage : {ShaderStage::Vertex, ShaderStage::Fragment}) {
        ShaderKey sk{stage, key.interp, key.lighting, key.precision};
        sk.primitiveId = stage == ShaderStage::Vertex || key.primitiveId;
        const EmbeddedSpirv* m = findEmbeddedSpirv(shaderModuleName(sk));
        ASSERT_NE(m, nullptr);
        const std::vector<uint32_t> source(m->words, m->words + m->wordCount);
        EXPECT_EQ(specializedSpirv(nextProcess, source, specConstantValues(key)),
                  specializedSpirv(handedOver, source, specConstantValues(key)));
    }
    EXPECT_EQ(handedOver.built, 2u) << "found in memory, not specialized again";
    EXPECT_EQ(handedOver.read, 0u);
    EXPECT_EQ(nextProcess.read, 2u);
    EXPECT_EQ(nextProcess.built, 0u);
}

// A cache that adopts another's modules (a thread's, made ahead of the frame) counts each as it was made
// there, read with its file or built; one it holds already stays its own, with neither the other's count
// nor its file, so that a driver's refusal never removes a file this cache did not read.
TEST_F(SpecializedSpirvFolder, AdoptedModulesKeepHowTheyWereMade) {
    SpecializedSpirvCache reader{dir.string()};
    std::string warnings;
    ASSERT_EQ(again(reader, warnings), clean);
    std::vector<SpecConstantValue> other = values;
    other[0].bits ^= 1;
    const std::vector<uint32_t> otherWords = specializedSpirv(reader, spirv, other);
    ASSERT_EQ(reader.read, 1u);
    ASSERT_EQ(reader.built, 1u);
    SpecializedSpirvCache frame; // in memory only, holding the first module already
    specializedSpirv(frame, spirv, values);
    adoptSpecializedSpirv(frame, std::move(reader));
    EXPECT_EQ(frame.built, 2u) << "its own, and the other module, built by the reader";
    EXPECT_EQ(frame.read, 0u) << "the module read by the reader is the one it held already";
    EXPECT_TRUE(frame.readFrom.empty());
    EXPECT_EQ(specializedSpirv(frame, spirv, other), otherWords);
    EXPECT_EQ(frame.built, 2u) << "the adopted module found in memory";
    EXPECT_TRUE(reader.modules.empty() && reader.readFrom.empty() && reader.read + reader.built == 0u);
    // Adopted into a cache without it, a module read keeps its file: the driver's refusal then removes it.
    SpecializedSpirvCache readAgain{dir.string()}, fresh;
    ASSERT_EQ(again(readAgain, warnings), clean);
    adoptSpecializedSpirv(fresh, std::move(readAgain));
    EXPECT_EQ(fresh.read, 1u);
    ASSERT_EQ(fresh.readFrom.size(), 1u);
    EXPECT_EQ(fresh.readFrom.begin()->second, path);
}

TEST_F(SpecializedSpirvFolder, DamagedFilesAreRebuiltWithOneWarningAndRepaired) {
    const std::string bytes = test::readFile(path);
    struct Damage {
        const char* name;
        std::function<void()> make;
        const char* warning;
        bool repaired; // a regular file in its place again afterwards
    };
    const Damage damages[] = {
        {"empty", [&] { test::writeFile(path, ""); }, "shorter than its header", true},
        {"garbage", [&] { test::writeFile(path, std::string(4096, 'x')); }, "not a specialized SPIR-V file",
         true},
        {"truncated", [&] { test::writeFile(path, bytes.substr(0, bytes.size() - 6)); },
         "its length does not match its header", true},
        {"one word more", [&] { test::writeFile(path, bytes + "abcd"); },
         "its length does not match its header", true},
        {"a flipped bit",
         [&] {
             std::string b = bytes;
             b[b.size() / 2] ^= 4;
             test::writeFile(path, b);
         },
         "its words are damaged", true},
        {"another module's file",
         [&] {
             std::string b = bytes;
             b[8] ^= 1; // the key
             test::writeFile(path, b);
         },
         "holds another module", true},
        {"a FIFO", [&] { ::mkfifo(path.c_str(), 0600); }, "is not a regular file", false},
        {"a link", [&] { std::filesystem::create_symlink("/dev/zero", path); }, "cannot be opened", false},
        {"a folder", [&] { std::filesystem::create_directory(path); }, "is a folder, not a file", false},
    };
    for (const Damage& d : damages) {
        std::filesystem::remove_all(path);
        d.make();
        SpecializedSpirvCache next{dir.string()};
        std::string warnings;
        EXPECT_EQ(again(next, warnings), clean) << d.name;
        EXPECT_EQ(next.built, 1u) << d.name;
        EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 1) << d.name << ": " << warnings;
        EXPECT_NE(warnings.find(path), std::string::npos) << d.name << ": " << warnings;
        EXPECT_NE(warnings.find(d.warning), std::string::npos) << d.name << ": " << warnings;
        EXPECT_NE(warnings.find("it is rebuilt"), std::string::npos) << d.name << ": " << warnings;
        if (d.repaired) {
            EXPECT_EQ(test::readFile(path), bytes) << d.name;
        }
    }
}

// A file rewritten with its header made right again (the checksum is FNV-1a of the key and the words, which
// anyone can recompute): `words` under `path`'s key.
std::string forged(const std::string& file, const std::vector<uint32_t>& words) {
    std::string b = file.substr(0, 32);
    uint64_t key, count = words.size();
    std::memcpy(&key, b.data() + 8, 8);
    uint64_t h = 0xcbf29ce484222325ull;
    auto add = [&](const void* p, size_t n) {
        for (size_t i = 0; i < n; ++i)
            h = (h ^ static_cast<const unsigned char*>(p)[i]) * 0x100000001b3ull;
    };
    add(&key, 8);
    add(words.data(), words.size() * 4);
    std::memcpy(b.data() + 16, &h, 8);
    std::memcpy(b.data() + 24, &count, 8);
    return b + std::string(reinterpret_cast<const char*>(words.data()), words.size() * 4);
}

TEST_F(SpecializedSpirvFolder, AFileWhoseChecksumWasRecomputedIsStillValidatedAndMatchedToItsStage) {
    const std::string bytes = test::readFile(path);
    std::vector<uint32_t> broken = clean;
    broken[broken.size() / 2] = 0xffff0001u; // an instruction of 65535 words: past the module's end
    std::vector<uint32_t> vertex = specializeSpirv(embedded(ShaderStage::Vertex), values);
    struct Plant {
        const char* name;
        std::string file;
        const char* warning;
    };
    const Plant plants[] = {
        {"a hash-valid module that is not valid SPIR-V", forged(bytes, broken), "is not valid SPIR-V ("},
        {"the vertex module under the fragment module's key", forged(bytes, vertex),
         "holds a module of another stage"},
    };
    for (const Plant& p : plants) {
        test::writeFile(path, p.file);
        SpecializedSpirvCache next{dir.string()};
        std::string warnings;
        EXPECT_EQ(again(next, warnings), clean) << p.name;
        EXPECT_EQ(next.built, 1u) << p.name;
        EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 1) << p.name << ": " << warnings;
        EXPECT_NE(warnings.find(path + ": " + p.warning), std::string::npos) << p.name << ": " << warnings;
        EXPECT_EQ(test::readFile(path), bytes) << p.name << ": the file is repaired";
    }
    // Another key's file copied under this name with its header's key rewritten: the checksum covers the key.
    std::vector<SpecConstantValue> other = values;
    other[0].bits ^= 1;
    SpecializedSpirvCache first{dir.string()};
    specializedSpirv(first, spirv, other);
    std::string copy = test::readFile(specializedSpirvPath(first, spirv, other));
    std::memcpy(copy.data() + 8, bytes.data() + 8, 8);
    test::writeFile(path, copy);
    SpecializedSpirvCache next{dir.string()};
    std::string warnings;
    EXPECT_EQ(again(next, warnings), clean);
    EXPECT_NE(warnings.find(path + ": its words are damaged; it is rebuilt"), std::string::npos) << warnings;
}

TEST_F(SpecializedSpirvFolder, AModuleTheDriverRefusedIsDroppedAndBuiltAgain) {
    SpecializedSpirvCache next{dir.string()};
    specializedSpirv(next, spirv, values);
    ASSERT_EQ(next.read, 1u);
    ::testing::internal::CaptureStderr();
    EXPECT_TRUE(dropReadSpecializedSpirv(next, spirv, values, "Vulkan call failed"));
    const std::string warnings = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(warnings,
              "phonglab: warning: " + path +
                  ": the driver refused a pipeline made with it (Vulkan call failed); it is rebuilt\n");
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_EQ(specializedSpirv(next, spirv, values), clean);
    EXPECT_EQ(next.built, 1u);
    EXPECT_TRUE(std::filesystem::exists(path)) << "written again";
    // A module this process built is not the folder's to drop: the failure is the caller's to report.
    EXPECT_FALSE(dropReadSpecializedSpirv(next, spirv, values, "Vulkan call failed"));
}

TEST_F(SpecializedSpirvFolder, AFolderThatCannotBeWrittenOnlyCostsTime) {
    std::filesystem::remove_all(dir);
    test::writeFile(dir, "a file where the folder would be");
    SpecializedSpirvCache cache{dir.string()};
    std::string warnings;
    EXPECT_EQ(again(cache, warnings), clean);
    EXPECT_EQ(warnings, "");
    std::filesystem::remove(dir);
}

TEST_F(SpecializedSpirvFolder, KeepsAtMostItsCapOfFilesTheOldestGoingFirst) {
    std::filesystem::remove(path);
    const auto old = std::filesystem::file_time_type::clock::now() - std::chrono::hours(24);
    for (size_t i = 0; i < kMaxSpecializedSpirvFiles + 10; ++i) {
        auto f = dir / ("old" + std::to_string(i) + ".spv");
        test::writeFile(f, "x");
        std::filesystem::last_write_time(f, old + std::chrono::seconds(i));
    }
    test::writeFile(dir / "notes.txt", "not the cache's");
    SpecializedSpirvCache cache{dir.string()};
    specializedSpirv(cache, spirv, values);
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        files += e.path().extension() == ".spv";
    EXPECT_EQ(files, kMaxSpecializedSpirvFiles);
    EXPECT_TRUE(std::filesystem::exists(path)) << "the new module is kept";
    EXPECT_FALSE(std::filesystem::exists(dir / "old0.spv")) << "the oldest goes";
    EXPECT_TRUE(
        std::filesystem::exists(dir / ("old" + std::to_string(kMaxSpecializedSpirvFiles + 9) + ".spv")));
    EXPECT_TRUE(std::filesystem::exists(dir / "notes.txt"));
}

TEST_F(SpecializedSpirvFolder, FutureDatedFilesDoNotMakeEveryNewModuleGo) {
    std::filesystem::remove(path);
    const auto future = std::filesystem::file_time_type::clock::now() + std::chrono::hours(24 * 365 * 10);
    for (size_t i = 0; i < kMaxSpecializedSpirvFiles; ++i) {
        auto f = dir / ("planted" + std::to_string(i) + ".spv");
        test::writeFile(f, "x");
        std::filesystem::last_write_time(f, future);
    }
    std::vector<SpecConstantValue> other = values;
    other[0].bits ^= 1;
    SpecializedSpirvCache cache{dir.string()};
    specializedSpirv(cache, spirv, values);
    specializedSpirv(cache, spirv, other);
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        files += e.path().extension() == ".spv";
    EXPECT_EQ(files, kMaxSpecializedSpirvFiles);
    EXPECT_TRUE(std::filesystem::exists(path)) << "the first new module is kept";
    EXPECT_TRUE(std::filesystem::exists(specializedSpirvPath(cache, spirv, other))) << "and the second";
    SpecializedSpirvCache next{dir.string()};
    specializedSpirv(next, spirv, values);
    EXPECT_EQ(next.read, 1u) << "and read by the next process";
}

} // namespace
