#pragma once
#include <stdexcept>
#include <string>

namespace pl {
// Every user-facing failure is one of these; the command line prints "phonglab: " + what() and exits 1.
struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};
} // namespace pl
