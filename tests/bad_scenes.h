#pragma once
// One small valid glTF file and, for every rejection rule of docs/scenes.md, a change that breaks it.
// Shared by the loader tests and the command-line tests, so each rule is proven at both levels.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace test {

inline std::string base64(const std::vector<unsigned char>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
        uint32_t n = uint32_t(data[i]) << 16;
        if (i + 1 < data.size()) n |= uint32_t(data[i + 1]) << 8;
        if (i + 2 < data.size()) n |= data[i + 2];
        out += table[(n >> 18) & 63];
        out += table[(n >> 12) & 63];
        out += i + 1 < data.size() ? table[(n >> 6) & 63] : '=';
        out += i + 2 < data.size() ? table[n & 63] : '=';
    }
    return out;
}

inline std::string bufferUri(const std::vector<float>& floats) {
    std::vector<unsigned char> bytes(floats.size() * 4);
    std::memcpy(bytes.data(), floats.data(), bytes.size());
    return "data:application/octet-stream;base64," + base64(bytes);
}

// A triangle facing +Z, a spot light above it, a camera looking at it.
inline nlohmann::json validGltf() {
    using nlohmann::json;
    json doc = json::parse(R"({
      "asset": {"version": "2.0"},
      "scene": 0,
      "scenes": [{"nodes": [0, 1, 2]}],
      "nodes": [
        {"mesh": 0},
        {"translation": [0, 0, 2], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"translation": [0, 0, 3], "camera": 0}
      ],
      "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100}}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
      "materials": [{"extras": {"phong": {"diffuse": [0.5, 0.5, 0.5], "specular": [0.5, 0.5, 0.5], "shininess": 30}}}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"byteLength": 36}],
      "extensionsUsed": ["KHR_lights_punctual"],
      "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "color": [1, 1, 1], "intensity": 2, "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.6}}
      ]}}
    })");
    doc["buffers"][0]["uri"] = bufferUri({-1, -1, 0, 1, -1, 0, 0, 1, 0});
    return doc;
}

struct BadScene {
    const char* rule;                          // what docs/scenes.md rejects
    std::function<void(nlohmann::json&)> edit; // breaks the valid file
    const char* element;                       // the error must name this element
};

inline std::vector<BadScene> badScenes() {
    using nlohmann::json;
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    return {
        {"malformed accessor bounds", [](json& d) { d["accessors"][0]["count"] = 4; }, "accessors[0]"},
        {"bufferView past its buffer", [](json& d) { d["bufferViews"][0]["byteLength"] = 48; },
         "bufferViews[0]"},
        {"NaN in geometry",
         [nan](json& d) {
             d["buffers"][0]["uri"] = bufferUri({-1, -1, 0, 1, nan, 0, 0, 1, 0});
         },
         "POSITION"},
        {"infinity in geometry",
         [inf](json& d) {
             d["buffers"][0]["uri"] = bufferUri({-1, -1, 0, 1, inf, 0, 0, 1, 0});
         },
         "POSITION"},
        {"transform overflowing to infinity",
         [](json& d) {
             d["nodes"][0]["matrix"] = {1e300, 0, 0, 0, 0, 1e300, 0, 0, 0, 0, 1e300, 0, 0, 0, 0, 1e300};
             d["nodes"].push_back({{"mesh", 0}, {"scale", {1e300, 1e300, 1e300}}});
             d["nodes"][0]["children"] = {3};
         },
         "nodes[3]"},
        {"light intensity overflowing to infinity",
         [](json& d) {
             auto& l = d["extensions"]["KHR_lights_punctual"]["lights"][0];
             l["color"] = {10, 10, 10};
             l["intensity"] = 1e308;
         },
         "lights[0].intensity"},
        {"negative material value",
         [](json& d) {
             d["materials"][0]["extras"]["phong"]["diffuse"] = {0.5, -0.1, 0.5};
         },
         "materials[0].extras.phong.diffuse[1]"},
        {"negative shininess", [](json& d) { d["materials"][0]["extras"]["phong"]["shininess"] = -1; },
         "materials[0].extras.phong.shininess"},
        {"negative base color",
         [](json& d) {
             d["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {1, -1, 1, 1};
         },
         "baseColorFactor[1]"},
        {"negative light intensity",
         [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = -2; },
         "lights[0].intensity"},
        {"negative light color",
         [](json& d) {
             d["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = {1, -1, 1};
         },
         "lights[0].color[1]"},
        {"negative attenuation",
         [](json& d) {
             d["extensions"]["KHR_lights_punctual"]["lights"][0]["extras"] = {
                 {"phong", {{"attenuation", {1, -1, 0}}}}};
         },
         "lights[0].extras.phong.attenuation[1]"},
        {"all-zero attenuation",
         [](json& d) {
             d["extensions"]["KHR_lights_punctual"]["lights"][0]["extras"] = {
                 {"phong", {{"attenuation", {0, 0, 0}}}}};
         },
         "lights[0].extras.phong.attenuation"},
        {"zero-length direction",
         [](json& d) {
             d["nodes"][1]["scale"] = {0, 0, 0};
         },
         "nodes[1]"},
        {"outer cone over pi/2",
         [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["spot"]["outerConeAngle"] = 1.6; },
         "lights[0].spot.outerConeAngle"},
        {"inner cone over outer",
         [](json& d) { d["extensions"]["KHR_lights_punctual"]["lights"][0]["spot"]["innerConeAngle"] = 0.7; },
         "lights[0].spot.innerConeAngle"},
        {"a point light's F cone over pi/2",
         [](json& d) {
             auto& l = d["extensions"]["KHR_lights_punctual"]["lights"][0];
             l["type"] = "point";
             l["extras"] = {{"phong", {{"spot", {{"outerConeAngle", 2.0}}}}}};
         },
         "lights[0].extras.phong.spot.outerConeAngle"},
        {"a point light's F cone that is not a number",
         [](json& d) {
             auto& l = d["extensions"]["KHR_lights_punctual"]["lights"][0];
             l["type"] = "point";
             l["extras"] = {{"phong", {{"spot", {{"innerConeAngle", "wide"}}}}}};
         },
         "lights[0].extras.phong.spot.innerConeAngle"},
        {"unsupported extensionsRequired",
         [](json& d) {
             d["extensionsRequired"] = {"KHR_draco_mesh_compression"};
             d["extensionsUsed"].push_back("KHR_draco_mesh_compression");
         },
         "KHR_draco_mesh_compression"},
        {"index out of range",
         [](json& d) {
             d["buffers"][0]["uri"] = bufferUri({-1, -1, 0, 1, -1, 0, 0, 1, 0, 0, 0, 0});
             d["buffers"][0]["byteLength"] = 48;
             d["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 12}});
             d["accessors"].push_back(
                 {{"bufferView", 1}, {"componentType", 5125}, {"count", 3}, {"type", "SCALAR"}});
             d["meshes"][0]["primitives"][0]["indices"] = 1;
             // indices 0, 0 and 0x40000000 as uint32 (the bytes of the floats 0, 0 and 2.0)
             std::vector<float> f = {-1, -1, 0, 1, -1, 0, 0, 1, 0, 0, 0, 2.0f};
             d["buffers"][0]["uri"] = bufferUri(f);
         },
         "indices"},
        {"signed index type",
         [](json& d) {
             d["buffers"][0]["uri"] = bufferUri({-1, -1, 0, 1, -1, 0, 0, 1, 0, 0, 0, 0});
             d["buffers"][0]["byteLength"] = 48;
             d["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 12}});
             d["accessors"].push_back(
                 {{"bufferView", 1}, {"componentType", 5124}, {"count", 3}, {"type", "SCALAR"}});
             d["meshes"][0]["primitives"][0]["indices"] = 1;
         },
         "indices"},
        {"node that is its own ancestor", [](json& d) { d["nodes"][0]["children"] = {0}; }, "nodes[0]"},
    };
}

} // namespace test
