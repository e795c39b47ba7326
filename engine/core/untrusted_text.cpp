#include "core/untrusted_text.h"
#include "core/error.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace pl {

// The length of the well-formed UTF-8 sequence at text[i] and its code point, or 0 where it is not one.
size_t utf8At(std::string_view text, size_t i, uint32_t& code) {
    const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char lead = byte(i);
    const size_t n = lead < 0x80         ? 1
                     : (lead >> 5) == 6  ? 2
                     : (lead >> 4) == 14 ? 3
                     : (lead >> 3) == 30 ? 4
                                         : 0;
    if (n == 0 || i + n > text.size()) return 0;
    code = n == 1 ? lead : lead & (0x7F >> n);
    for (size_t k = 1; k < n; ++k) {
        if ((byte(i + k) & 0xC0) != 0x80) return 0;
        code = code << 6 | (byte(i + k) & 0x3F);
    }
    static const uint32_t smallest[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < smallest[n] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
        return 0; // overlong, surrogate
    return n;
}

std::string printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    auto hex = [&](unsigned char c) {
        char code[5];
        std::snprintf(code, sizeof code, "\\x%02x", c);
        out += code;
    };
    for (size_t i = 0; i < text.size();) {
        uint32_t code = 0;
        const size_t n = utf8At(text, i, code);
        // Controls (C0, DEL, C1 such as CSI) and bytes that are no UTF-8, which a terminal in another
        // encoding would read as C1 controls: shown escaped. Bidirectional controls, which reorder what
        // follows them on the line, and invisible ones are shown as \u escapes.
        const bool invisible = code == 0x061C || (code >= 0x200B && code <= 0x200F) ||
                               (code >= 0x202A && code <= 0x202E) || (code >= 0x2060 && code <= 0x2069) ||
                               code == 0xFEFF;
        if (n > 1 && invisible) {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\u%04x", unsigned(code));
            out += escaped;
            i += n;
        } else if (n == 0 || code < 0x20 || code == 0x7F || (code >= 0x80 && code <= 0x9F)) {
            for (size_t k = 0; k < std::max<size_t>(n, 1); ++k)
                hex(static_cast<unsigned char>(text[i + k]));
            i += std::max<size_t>(n, 1);
        } else {
            out.append(text.substr(i, n));
            i += n;
        }
    }
    return out;
}

std::string printableLines(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (size_t at = 0; at <= text.size();) {
        size_t end = text.find('\n', at);
        if (end == std::string_view::npos) end = text.size();
        out += printable(text.substr(at, end - at));
        if (end < text.size()) out += '\n';
        at = end + 1;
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

void printErrorLines(const std::string& rawLines, const std::string& context) {
    // A folder's name may hold a newline: escaped where it appears, it no longer splits a message in two.
    std::string lines = rawLines;
    if (context.find('\n') != std::string::npos)
        for (size_t at = lines.find(context); at != std::string::npos; at = lines.find(context, at + 1))
            lines.replace(at, context.size(), printable(context));
    const std::string shownContext = context.find('\n') != std::string::npos ? printable(context) : context;
    for (size_t at = 0; at < lines.size();) {
        size_t end = lines.find('\n', at);
        if (end == std::string::npos) end = lines.size();
        std::string line = lines.substr(at, end - at);
        if (!shownContext.empty() && line.rfind(shownContext, 0) != 0) line = shownContext + ": " + line;
        if (end > at) std::fprintf(stderr, "phonglab: %s\n", printable(line).c_str());
        at = end + 1;
    }
}

void warn(const std::string& text) {
    std::fprintf(stderr, "phonglab: warning: %s\n", printable(text).c_str());
}

} // namespace pl
