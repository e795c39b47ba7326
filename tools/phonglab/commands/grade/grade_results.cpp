#include "commands/grade/grade_results.h"

#include "core/error.h"
#include "core/output_files.h"
#include "core/untrusted_file.h"
#include "core/untrusted_text.h"

#include <nlohmann/json.hpp>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace pl {
namespace {

using nlohmann::json;

constexpr const char* kSchema = "phonglab-grade/1";
// Another job's results file: a class of a few hundred folders is a few MiB.
constexpr uint64_t kMaxResultsBytes = uint64_t(64) << 20;

json toJson(const StateRecord& s) {
    json j = {{"name", s.name},           {"diagnostic", s.diagnostic}, {"pass", s.pass},
              {"share_off", s.shareOff},  {"max_error", s.maxError},    {"cause", s.cause},
              {"cause_text", s.causeText}};
    j["worst_pixel"] = s.worstPixel ? json(*s.worstPixel) : json(nullptr);
    if (!std::isfinite(s.maxError)) j["max_error"] = nullptr; // JSON has no infinity
    return j;
}

json toJson(const SolutionRecord& s) {
    json states = json::array();
    for (const StateRecord& st : s.states)
        states.push_back(toJson(st));
    return {{"folder", s.folder},     {"shaders", s.shaders},   {"fragment", s.fragment},
            {"verdict", s.verdict},   {"error", s.error},       {"interpretation", s.interpretation},
            {"summary", s.summary},   {"cause", s.cause},       {"bonus", s.bonus},
            {"inferred", s.inferred}, {"unfilled", s.unfilled}, {"states", states}};
}

// A field of an untrusted record, of the type the schema says, or a one-line error naming where it is.
template <class T> T field(const json& j, const char* key, const std::string& where) {
    if (!j.is_object() || !j.contains(key)) throw Error(where + ": no \"" + key + "\"");
    const json& v = j.at(key);
    if constexpr (std::is_same_v<T, std::string>) {
        if (!v.is_string()) throw Error(where + ": \"" + key + "\" is not a string");
    } else if constexpr (std::is_same_v<T, bool>) {
        if (!v.is_boolean()) throw Error(where + ": \"" + key + "\" is not true or false");
    } else if constexpr (std::is_same_v<T, double>) {
        if (v.is_null()) return T(INFINITY);
        if (!v.is_number()) throw Error(where + ": \"" + key + "\" is not a number");
    } else if constexpr (std::is_same_v<T, uint32_t>) {
        if (!v.is_number_unsigned() || v.get<uint64_t>() > 65536)
            throw Error(where + ": \"" + key + "\" is not a size");
    }
    return v.get<T>();
}

std::vector<std::string> strings(const json& j, const char* key, const std::string& where) {
    if (!j.contains(key) || !j.at(key).is_array()) throw Error(where + ": \"" + key + "\" is not a list");
    std::vector<std::string> out;
    for (const json& v : j.at(key)) {
        if (!v.is_string()) throw Error(where + ": \"" + key + "\" holds something that is not a string");
        out.push_back(v.get<std::string>());
    }
    return out;
}

SolutionRecord solutionFrom(const json& j, const std::string& where) {
    SolutionRecord s;
    s.folder = field<std::string>(j, "folder", where);
    s.shaders = field<std::string>(j, "shaders", where);
    s.fragment = field<std::string>(j, "fragment", where);
    s.verdict = field<std::string>(j, "verdict", where);
    if (s.verdict != "pass" && s.verdict != "fail" && s.verdict != "ungraded")
        throw Error(where + ": \"verdict\" is none of pass, fail, ungraded");
    s.error = field<std::string>(j, "error", where);
    s.interpretation = field<std::string>(j, "interpretation", where);
    s.summary = field<std::string>(j, "summary", where);
    s.cause = field<std::string>(j, "cause", where);
    s.bonus = field<bool>(j, "bonus", where);
    s.inferred = strings(j, "inferred", where);
    s.unfilled = strings(j, "unfilled", where);
    if (!j.contains("states") || !j.at("states").is_array())
        throw Error(where + ": \"states\" is not a list");
    for (const json& st : j.at("states")) {
        StateRecord r;
        const std::string at = where + ", a state";
        r.name = field<std::string>(st, "name", at);
        r.diagnostic = field<bool>(st, "diagnostic", at);
        r.pass = field<bool>(st, "pass", at);
        r.shareOff = field<double>(st, "share_off", at);
        r.maxError = field<double>(st, "max_error", at);
        r.cause = field<std::string>(st, "cause", at);
        r.causeText = field<std::string>(st, "cause_text", at);
        if (!st.contains("worst_pixel")) throw Error(at + ": no \"worst_pixel\"");
        if (!st.at("worst_pixel").is_null()) r.worstPixel = field<std::string>(st, "worst_pixel", at);
        s.states.push_back(std::move(r));
    }
    return s;
}

// Text for XML: the student's words escaped for a terminal first (untrusted_text.h), then as XML.
std::string xml(const std::string& text) {
    std::string out;
    for (char c : printable(text)) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

std::string dumped(const json& j) {
    // A name in another encoding is not valid UTF-8: replaced, never an exception.
    return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

} // namespace

std::string percent(double share) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f%%", 100.0 * share);
    return text;
}

size_t GradeRecord::passed() const {
    size_t n = 0;
    for (const SolutionRecord& s : solutions)
        n += s.verdict == "pass";
    return n;
}

std::string reportSlug(const std::string& name) {
    std::string out;
    for (char c : name)
        out += std::isalnum(static_cast<unsigned char>(c)) ? char(std::tolower(static_cast<unsigned char>(c)))
                                                           : '-';
    while (out.find("--") != std::string::npos)
        out.erase(out.find("--"), 1);
    return out;
}

std::string reportFolder(const std::string& dir, size_t index) {
    std::filesystem::path p = std::filesystem::path(dir).lexically_normal();
    std::string name = p.filename().empty() ? p.parent_path().filename().string() : p.filename().string();
    return std::to_string(index + 1) + "-" + reportSlug(name);
}

std::string gradeJson(const GradeRecord& r) {
    json solutions = json::array();
    for (const SolutionRecord& s : r.solutions)
        solutions.push_back(toJson(s));
    const json j = {{"schema", kSchema},           {"scene", r.scene},
                    {"size", {r.width, r.height}}, {"passed", r.passed()},
                    {"total", r.solutions.size()}, {"solutions", solutions}};
    return dumped(j);
}

std::string gradeJunit(const GradeRecord& r) {
    size_t tests = 0, failures = 0, errors = 0;
    std::ostringstream suites;
    for (const SolutionRecord& s : r.solutions) {
        const std::string name = xml(s.folder);
        if (s.verdict == "ungraded") {
            // One test case that errs: the folder could not be graded at all.
            ++tests, ++errors;
            suites << "  <testsuite name=\"" << name << "\" tests=\"1\" failures=\"0\" errors=\"1\">\n"
                   << "    <testcase classname=\"" << name << "\" name=\"not graded\">\n"
                   << "      <error message=\"" << xml(s.error) << "\" type=\"ungraded\"/>\n"
                   << "    </testcase>\n  </testsuite>\n";
            continue;
        }
        size_t failed = 0;
        for (const StateRecord& st : s.states)
            failed += !st.pass;
        tests += s.states.size();
        failures += failed;
        suites << "  <testsuite name=\"" << name << "\" tests=\"" << s.states.size() << "\" failures=\""
               << failed << "\" errors=\"0\">\n";
        for (const StateRecord& st : s.states) {
            suites << "    <testcase classname=\"" << name << "\" name=\"" << xml(st.name)
                   << (st.diagnostic ? " (diagnostic)" : "") << "\"";
            if (st.pass) {
                suites << "/>\n";
                continue;
            }
            suites << ">\n      <failure message=\"" << xml(st.causeText) << "\" type=\""
                   << xml(st.cause.empty() ? "not recognized" : st.cause) << "\">" << percent(st.shareOff)
                   << " of the pixels off";
            if (st.worstPixel) suites << "; " << xml(*st.worstPixel);
            suites << "</failure>\n    </testcase>\n";
        }
        suites << "  </testsuite>\n";
    }
    std::ostringstream out;
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"phonglab grade\" tests=\"" << tests
        << "\" failures=\"" << failures << "\" errors=\"" << errors << "\">\n"
        << suites.str() << "</testsuites>\n";
    return out.str();
}

std::string gradeSummaryMarkdown(const GradeRecord& r) {
    std::ostringstream md;
    md << "# phonglab grade: " << r.passed() << " of " << r.solutions.size() << " solutions pass\n\nScene "
       << markdownText(r.scene) << ", " << r.width << "x" << r.height
       << ".\n\n| solution | result | verdict |\n|---|---|---|\n";
    for (size_t i = 0; i < r.solutions.size(); ++i) {
        const SolutionRecord& s = r.solutions[i];
        md << "| [" << markdownText(s.folder) << "](" << reportFolder(s.folder, i) << "/report.md) | "
           << (s.verdict == "pass" ? "PASS" : "FAIL") << " | " << markdownText(s.summary) << " |\n";
    }
    return md.str();
}

GradeRecord readGradeJson(const std::string& path) {
    const std::vector<unsigned char> bytes = readUntrustedFile(path, kMaxResultsBytes);
    const json j = json::parse(bytes.begin(), bytes.end(), nullptr, false);
    if (j.is_discarded()) throw Error(path + ": not JSON");
    if (!j.is_object() || !j.contains("schema") || j.at("schema") != kSchema)
        throw Error(path + std::string(": not a results file of phonglab grade (schema \"") + kSchema +
                    "\")");
    GradeRecord r;
    r.scene = field<std::string>(j, "scene", path);
    const json& size = j.contains("size") ? j.at("size") : json();
    if (!size.is_array() || size.size() != 2 || !size[0].is_number_unsigned() ||
        !size[1].is_number_unsigned() || size[0].get<uint64_t>() > 65536 || size[1].get<uint64_t>() > 65536)
        throw Error(path + ": \"size\" is not [width, height]");
    r.width = size[0].get<uint32_t>();
    r.height = size[1].get<uint32_t>();
    if (!j.contains("solutions") || !j.at("solutions").is_array())
        throw Error(path + ": \"solutions\" is not a list");
    for (const json& s : j.at("solutions"))
        r.solutions.push_back(solutionFrom(s, path + ": solution " + std::to_string(r.solutions.size() + 1)));
    return r;
}

void writeGradeResults(const GradeRecord& record, const std::string& jsonPath, const std::string& junitPath,
                       const std::string& summaryDir) {
    std::vector<OutputFile> files;
    auto add = [&](const std::string& path, const std::string& text, const char* option) {
        // A CI job names its files under folders of its own (results/NAME.json): made, as --out's is.
        const std::filesystem::path parent = std::filesystem::path(path).parent_path();
        if (!parent.empty()) makeOutputFolder(parent.string(), std::string(option) + " " + path);
        files.push_back({path, std::vector<unsigned char>(text.begin(), text.end())});
    };
    if (!jsonPath.empty()) add(jsonPath, gradeJson(record), "--json");
    if (!junitPath.empty()) add(junitPath, gradeJunit(record), "--junit");
    if (!summaryDir.empty())
        add((std::filesystem::path(summaryDir) / "summary.md").string(), gradeSummaryMarkdown(record),
            "--out");
    writeFilesAtomically(files);
}

int runGradeSummary(const std::vector<std::string>& jsonFiles, const std::string& summaryDir,
                    const std::string& jsonPath, const std::string& junitPath) {
    GradeRecord joined;
    for (const std::string& path : jsonFiles) {
        GradeRecord r = readGradeJson(path);
        if (&path == &jsonFiles.front()) {
            joined.scene = r.scene;
            joined.width = r.width;
            joined.height = r.height;
        } else if (r.scene != joined.scene || r.width != joined.width || r.height != joined.height) {
            throw Error(path + ": graded on " + r.scene + " at " + std::to_string(r.width) + "x" +
                        std::to_string(r.height) + ", not as " + jsonFiles.front() + " was");
        }
        for (SolutionRecord& s : r.solutions)
            joined.solutions.push_back(std::move(s));
    }
    for (const SolutionRecord& s : joined.solutions)
        std::printf("%s  %s: %s\n", s.verdict == "pass" ? "PASS" : "FAIL", printable(s.folder).c_str(),
                    printable(s.summary).c_str());
    std::printf("%zu of %zu solutions pass\n", joined.passed(), joined.solutions.size());
    if (!summaryDir.empty()) makeOutputFolder(summaryDir, "--out");
    writeGradeResults(joined, jsonPath, junitPath, summaryDir);
    return joined.passed() == joined.solutions.size() ? 0 : 1;
}

} // namespace pl
