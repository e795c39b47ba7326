#pragma once
// Numbers written once for every module.

namespace pl {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadiansPerDegree = kPi / 180.0;

} // namespace pl
