#pragma once
// A module's specialization constants given their values and compiled out, before the driver sees it: the
// dead branches of the uber-shader gone, so a driver that parses and optimizes every instruction it is given
// (lavapipe) has a third of them left (docs/specialization.md, "Specialized SPIR-V").
#include <cstdint>
#include <string>
#include <vector>

namespace pl {

// One constant_id and its value as 32 bits (an int's, or 0 and 1 for a bool).
struct SpecConstantValue {
    uint32_t id;
    uint32_t bits;
};

// Throws pl::Error when SPIRV-Tools rejects the module.
std::vector<uint32_t> specializeSpirv(const std::vector<uint32_t>& spirv,
                                      const std::vector<SpecConstantValue>& values);

// SPIRV-Tools' validator for Vulkan 1.3; false with its first message in `problem`.
bool validSpirv(const std::vector<uint32_t>& spirv, std::string& problem);

// Changes whenever specializeSpirv could give other words for the same input: part of a cached module's key.
const char* spirvSpecializerVersion();

} // namespace pl
