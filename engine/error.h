#pragma once
#include <cstdio>
#include <stdexcept>
#include <string>

namespace pl {
// Every user-facing failure is one of these; the command line prints "phonglab: " + what() and exits 1.
struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A problem that does not stop the command, as one line on stderr.
inline void warn(const std::string& text) {
    std::fprintf(stderr, "phonglab: warning: %s\n", text.c_str());
}
} // namespace pl
