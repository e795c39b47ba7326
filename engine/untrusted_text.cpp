#include "untrusted_text.h"

#include <cstdio>
#include <cstring>

namespace pl {

std::string printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    auto hex = [&](unsigned char c) {
        char code[5];
        std::snprintf(code, sizeof code, "\\x%02x", c);
        out += code;
    };
    for (size_t i = 0; i < text.size(); ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c < 0x20 || c == 0x7F) {
            hex(c);
        } else if (c == 0xC2 && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
                   static_cast<unsigned char>(text[i + 1]) <= 0x9F) {
            hex(c); // U+0080..U+009F: C1 controls, CSI among them
            hex(static_cast<unsigned char>(text[++i]));
        } else {
            out += char(c);
        }
    }
    return out;
}

std::string markdownText(std::string_view text) {
    std::string out;
    for (char c : printable(text)) {
        if (c == '<')
            out += "&lt;";
        else if (c == '>')
            out += "&gt;";
        else if (c == '&')
            out += "&amp;";
        else if (std::strchr("\\`*_{}[]()#+-.!|~", c))
            out += '\\', out += c;
        else
            out += c;
    }
    return out;
}

void printErrorLines(const std::string& lines, const std::string& context) {
    for (size_t at = 0; at < lines.size();) {
        size_t end = lines.find('\n', at);
        if (end == std::string::npos) end = lines.size();
        std::string line = lines.substr(at, end - at);
        if (!context.empty() && line.rfind(context, 0) != 0) line = context + ": " + line;
        if (end > at) std::fprintf(stderr, "phonglab: %s\n", printable(line).c_str());
        at = end + 1;
    }
}

} // namespace pl
