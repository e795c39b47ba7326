#pragma once
// Readable names for the parameterized tests. gtest allows letters, digits and '_' in a name, so a case is
// its values joined by '_' (SpecializedEqualsUber.BitForBit/materials_flat_vertex_blinn), and PrintTo makes
// the
// "# GetParam() = ..." that ctest shows beside it print the same values: ("materials", flat, vertex, blinn).
#include "core/shading.h"
#include "helpers.h"

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <tuple>
#include <type_traits>

namespace pl {

// Found by gtest's printer through the enums' namespace.
inline void PrintTo(Interp v, std::ostream* os) {
    *os << name(v);
}
inline void PrintTo(Lighting v, std::ostream* os) {
    *os << name(v);
}
inline void PrintTo(Specular v, std::ostream* os) {
    *os << name(v);
}
inline void PrintTo(Precision v, std::ostream* os) {
    *os << name(v);
}

} // namespace pl

namespace test {

inline std::string namePart(const std::string& s) {
    return testName(s);
}
template <class E>
requires std::is_enum_v<E> std::string namePart(E v) {
    return pl::name(v);
}

template <class T> std::string nameOf(const T& value) {
    return namePart(value);
}
template <class... T> std::string nameOf(const std::tuple<T...>& values) {
    std::string out;
    std::apply([&](const auto&... v) { ((out += (out.empty() ? "" : "_") + namePart(v)), ...); }, values);
    return out;
}

// The name generator: INSTANTIATE_TEST_SUITE_P(..., test::ParamName{}).
struct ParamName {
    template <class T> std::string operator()(const ::testing::TestParamInfo<T>& info) const {
        return nameOf(info.param);
    }
};

} // namespace test
