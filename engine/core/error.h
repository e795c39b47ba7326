#pragma once
#include <cstdio>
#include <stdexcept>
#include <string>

namespace pl {
// Every user-facing failure is one of these; the command line prints "phonglab: " + what() and exits 1.
struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A problem that does not stop the command, as one line on stderr, escaped (untrusted_text.h): warnings
// quote the files they are about.
void warn(const std::string& text);
} // namespace pl
