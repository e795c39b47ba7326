#include "shaderc/spirv_specialize.h"

#include "core/error.h"

#include <spirv-tools/libspirv.hpp>
#include <spirv-tools/optimizer.hpp>

#include <unordered_map>

namespace pl {

// The passes, in order. Only what removes code a constant decides: functions inlined so that a test such as
// effect(bit) sees its constant, locals turned to SSA values so that constant propagation reaches the
// branches, then the dead branches, functions and instructions removed. No pass that reorders or combines
// arithmetic (SPIRV-Tools' -O folds and merges float instructions), so the driver is given the same float
// expressions it would have kept itself; tests/test_specialization.cpp holds the frames to the uber
// pipeline's.
std::vector<uint32_t> specializeSpirv(const std::vector<uint32_t>& spirv,
                                      const std::vector<SpecConstantValue>& values) {
    std::unordered_map<uint32_t, std::vector<uint32_t>> defaults;
    for (const SpecConstantValue& v : values)
        defaults[v.id] = {v.bits};
    spvtools::Optimizer optimizer(SPV_ENV_VULKAN_1_3);
    std::string messages;
    optimizer.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t&, const char* m) {
        if (messages.empty()) messages = m;
    });
    optimizer.RegisterPass(spvtools::CreateSetSpecConstantDefaultValuePass(defaults))
        .RegisterPass(spvtools::CreateFreezeSpecConstantValuePass())
        .RegisterPass(spvtools::CreateFoldSpecConstantOpAndCompositePass())
        .RegisterPass(spvtools::CreateMergeReturnPass())
        .RegisterPass(spvtools::CreateInlineExhaustivePass())
        .RegisterPass(spvtools::CreateSSARewritePass())
        .RegisterPass(spvtools::CreateCCPPass())
        .RegisterPass(spvtools::CreateDeadBranchElimPass())
        .RegisterPass(spvtools::CreateEliminateDeadFunctionsPass())
        .RegisterPass(spvtools::CreateAggressiveDCEPass(true));
    spvtools::OptimizerOptions options;
    options.set_run_validator(false); // the input is the build's own, validated by its tests
    std::vector<uint32_t> out;
    if (!optimizer.Run(spirv.data(), spirv.size(), &out, options))
        throw Error("SPIR-V specialization failed: " +
                    (messages.empty() ? std::string("no message") : messages));
    return out;
}

bool validSpirv(const std::vector<uint32_t>& spirv, std::string& problem) {
    spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_3);
    problem.clear();
    tools.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t&, const char* m) {
        if (problem.empty()) problem = m;
    });
    if (tools.Validate(spirv)) return true;
    if (problem.empty()) problem = "invalid SPIR-V";
    return false;
}

const char* spirvSpecializerVersion() {
    // SPIRV-Tools' own version string, and this file's pass list (bump the suffix when the list changes).
    static const std::string version = std::string(spvSoftwareVersionDetailsString()) + "/passes-2";
    return version.c_str();
}

} // namespace pl
