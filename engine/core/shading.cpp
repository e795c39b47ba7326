#include "core/shading.h"

namespace pl {

const char* name(Interp v) {
    switch (v) {
    case Interp::Flat:
        return "flat";
    case Interp::NoPerspective:
        return "noperspective";
    default:
        return "smooth";
    }
}
const char* name(Lighting v) {
    return v == Lighting::Vertex ? "vertex" : "fragment";
}
const char* name(Specular v) {
    return v == Specular::Phong ? "phong" : "blinn";
}

const char* name(Precision v) {
    return v == Precision::Float16 ? "float16" : v == Precision::Float64 ? "float64" : "float32";
}

const char* name(NoPerspectivePath v) {
    return v == NoPerspectivePath::Qualifier     ? "qualifier"
           : v == NoPerspectivePath::SmoothOverW ? "smooth-w"
                                                 : "auto";
}

std::optional<NoPerspectivePath> parseNoPerspectivePath(const std::string& s) {
    for (NoPerspectivePath v :
         {NoPerspectivePath::Auto, NoPerspectivePath::Qualifier, NoPerspectivePath::SmoothOverW})
        if (s == name(v)) return v;
    return std::nullopt;
}

std::optional<Precision> parsePrecision(const std::string& s) {
    for (Precision v : {Precision::Float32, Precision::Float16, Precision::Float64})
        if (s == name(v)) return v;
    return std::nullopt;
}

std::optional<Interp> parseInterp(const std::string& s) {
    for (Interp v : {Interp::Smooth, Interp::Flat, Interp::NoPerspective})
        if (s == name(v)) return v;
    return std::nullopt;
}
std::optional<Lighting> parseLighting(const std::string& s) {
    for (Lighting v : {Lighting::Fragment, Lighting::Vertex})
        if (s == name(v)) return v;
    return std::nullopt;
}
std::optional<Specular> parseSpecular(const std::string& s) {
    for (Specular v : {Specular::Blinn, Specular::Phong})
        if (s == name(v)) return v;
    return std::nullopt;
}

} // namespace pl
