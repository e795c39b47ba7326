#pragma once
// Text that someone else wrote, on its way to a terminal or a Markdown report: a student's shader and its
// compiler messages, the names of their folders and files (docs/security.md, "Students' folders").
#include <string>
#include <string_view>

namespace pl {

// The text with every control character shown escaped (\x1b, \x07, ...), C1 controls in UTF-8 too, so that
// no escape sequence reaches a terminal, and bidirectional and zero-width controls as \u202e and the like, so
// that none reorders or hides what a line shows; newlines included: pass one line at a time.
std::string printable(std::string_view text);

// Text of several lines (a report for stdout) with each line printable(), its newlines kept.
std::string printableLines(std::string_view text);

// One line of text for Markdown prose or a table cell: printable(), with Markdown's punctuation
// backslash-escaped and HTML's < > & as entities, so that it shows as written and never as a link, markup,
// an image or a column.
std::string markdownText(std::string_view text);

// Each line of `lines` (as compiler logs and error lists hold them) as its own "phonglab: " line on stderr,
// printable(); a line that does not start with `context` (a folder's path) gets "context: " before it, so
// that each line of a batch says whose it is.
void printErrorLines(const std::string& lines, const std::string& context = "");

} // namespace pl
