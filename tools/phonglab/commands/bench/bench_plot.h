#pragma once
// The bench's Pareto plot: error against GPU time per frame, one panel per scene (docs/bench.md).
#include <nlohmann/json.hpp>

#include <string>

namespace pl {

// report.json's cases as an SVG document.
std::string paretoSvg(const nlohmann::json& cases, const std::string& device);

} // namespace pl
