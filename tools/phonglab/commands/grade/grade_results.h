#pragma once
// phonglab grade's results as CI systems and gradebooks read them (docs/lab-shaders.md, "Results for CI and
// gradebooks"): one record per graded folder, written as JSON (a stable schema, "phonglab-grade/1") and as
// JUnit XML (a test case per state), and joined again from many jobs' JSON into the summary one call writes.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pl {

struct StateRecord {
    std::string name;
    bool diagnostic = false, pass = false;
    double shareOff = 0, maxError = 0;
    std::string cause;     // the mistake's short name; empty where none is proven
    std::string causeText; // the line's words: the cause and what was seen, or the term that differs
    std::optional<std::string> worstPixel; // the failed state's worst pixel, in one line
};

struct SolutionRecord {
    std::string folder;   // as given (" (bonus)" added for a FragmentShaderBonus.glsl)
    std::string shaders;  // the folder the files were in
    std::string fragment; // the fragment shader's file name
    std::string verdict;  // "pass", "fail" or "ungraded"
    std::string error;    // why it was not graded
    std::string interpretation, summary, cause;
    bool bonus = false;
    std::vector<std::string> inferred, unfilled;
    std::vector<StateRecord> states;
};

struct GradeRecord {
    std::string scene;
    uint32_t width = 0, height = 0;
    std::vector<SolutionRecord> solutions;
    size_t passed() const;
};

std::string gradeJson(const GradeRecord& record);
std::string gradeJunit(const GradeRecord& record);
// REPORT_DIR/summary.md's text: one row per folder, linking REPORT_DIR/<n>-<folder>/report.md.
std::string gradeSummaryMarkdown(const GradeRecord& record);
// With several solutions, each one's report is in REPORT_DIR/<index>-<folder name>.
std::string reportFolder(const std::string& dir, size_t index);
// A share of the pixels as the lines and reports print it: "3.65%".
std::string percent(double share);
// A name as a file name: lower-case letters and digits, runs of anything else one '-'.
std::string reportSlug(const std::string& name);

// Reads a JSON file gradeJson wrote (another job's, untrusted: size-bounded, every field type-checked).
// Throws pl::Error("PATH: what is wrong").
GradeRecord readGradeJson(const std::string& path);

// The outputs a run asked for (--json, --junit, --out's summary.md), written atomically.
void writeGradeResults(const GradeRecord& record, const std::string& jsonPath, const std::string& junitPath,
                       const std::string& summaryDir);

// grade --summary A.json B.json ...: the jobs' records joined in the order given, their lines printed as one
// call prints them, and the outputs written. Exit status as grade's.
int runGradeSummary(const std::vector<std::string>& jsonFiles, const std::string& summaryDir,
                    const std::string& jsonPath, const std::string& junitPath);

} // namespace pl
