#pragma once
// Specialized SPIR-V, built once and kept: specializing the uber-shader costs SPIRV-Tools about as much as
// it saves the driver, so each module is kept in memory and in a folder beside the pipeline cache, one file
// per module and constants (docs/specialization.md, "Specialized SPIR-V"). A file there is checked like any
// input (docs/security.md): one that is not whole or not for its key is rebuilt with a warning.
#include "shaderc/spirv_specialize.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pl {

struct SpecializedSpirvCache {
    std::string dir; // empty: kept in memory only
    std::map<uint64_t, std::vector<uint32_t>> modules;
    unsigned built = 0, read = 0;             // modules specialized here, and read from `dir`, this process
    std::map<uint64_t, std::string> readFrom; // the modules read from `dir`: key, file
};

// The module with those constants compiled out: from memory, from the folder, or specialized now and kept.
const std::vector<uint32_t>& specializedSpirv(SpecializedSpirvCache& cache,
                                              const std::vector<uint32_t>& spirv,
                                              const std::vector<SpecConstantValue>& values);

// Moves `from`'s modules (specialized or read by another cache) into `into`, each counted as built or read
// as it was there, and a module read with its file; a module `into` holds already stays `into`'s. The
// frame then finds in memory what a thread prepared ahead of it.
void adoptSpecializedSpirv(SpecializedSpirvCache& into, SpecializedSpirvCache&& from);

// After the driver refused a pipeline made with this module: when it was read from the folder, removes its
// file and its copy in memory, warns naming the file, and returns true (the caller asks specializedSpirv
// again, which specializes it anew). False for a module this process built.
bool dropReadSpecializedSpirv(SpecializedSpirvCache& cache, const std::vector<uint32_t>& spirv,
                              const std::vector<SpecConstantValue>& values, const std::string& failure);

// The file that holds a module's specialization (for the tests that damage it).
std::string specializedSpirvPath(const SpecializedSpirvCache& cache, const std::vector<uint32_t>& spirv,
                                 const std::vector<SpecConstantValue>& values);

// The most files the folder keeps: past it the oldest go, so edited shaders do not fill it.
constexpr size_t kMaxSpecializedSpirvFiles = 1024;

} // namespace pl
