// Specialized SPIR-V (engine/render/specialized_spirv.h): the constants compiled out before the driver sees
// the module, and the folder that keeps each module treated as input someone else may have damaged.
#include "helpers.h"
#include "../shaders/shared_types.h"
#include "render/effects.h"
#include "render/pipelines.h"
#include "render/specialized_spirv.h"
#include "scene/load_scene.h"
#include "shaderc/shader_variants.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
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

} // namespace
