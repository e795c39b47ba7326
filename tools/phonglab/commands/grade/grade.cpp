#include "commands/grade/grade.h"

#include "commands/grade/grade_results.h"

#include "core/error.h"
#include "core/image.h"
#include "lab/lab_folder.h"
#include "lab/lab_grade.h"
#include "core/output_files.h"
#include "core/untrusted_text.h"
#include "scene/load_scene.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace pl {
namespace {

// One program to grade: a folder's lab pair, or its bonus beside it.
struct Entry {
    std::string label;   // the folder as given, with " (bonus)" for its FragmentShaderBonus.glsl
    std::string shaders; // the folder that holds the files
    const char* fragmentFile;
};

// Why a folder was not graded, in a phrase: its first error without the folder's name before it.
std::string firstErrorReason(const LabGrade& g, const std::string& folder) {
    std::string line = g.errors.substr(0, g.errors.find('\n'));
    if (line.rfind(folder + ": ", 0) == 0) line.erase(0, folder.size() + 2);
    return line;
}

// Where the frame is off, over the reference dimmed to gray: red where a channel is just past the tolerance,
// yellow from a quarter up.
Image heatMap(const Image& frame, const Image& reference) {
    Image out(frame.width, frame.height);
    for (size_t p = 0; p < size_t(frame.width) * frame.height; ++p) {
        double error = 0, gray = 0;
        bool off = false;
        for (int k = 0; k < 3; ++k) {
            const double a = frame.rgb[3 * p + size_t(k)], b = reference.rgb[3 * p + size_t(k)];
            error = std::max(error, std::isfinite(a) ? std::abs(a - b) : INFINITY);
            off = off || labChannelOff(a, b);
            gray += b / 3;
        }
        float* c = &out.rgb[3 * p];
        if (off) {
            c[0] = 1.0f;
            c[1] = float(std::min(error / 0.25, 1.0));
            c[2] = 0.0f;
        } else {
            c[0] = c[1] = c[2] = float(0.3 * std::clamp(gray, 0.0, 1.0));
        }
    }
    return out;
}

Image finiteCopy(Image image) {
    for (float& v : image.rgb)
        if (!std::isfinite(v)) v = 1.0f; // shown white in the report; counted in the state's line
    return image;
}

std::string causeText(const LabStateGrade& s) {
    if (s.nonFinite) return "the shader writes NaN or infinity (" + std::to_string(s.nonFinite) + " values)";
    if (s.cause)
        return "likeliest cause: " + std::string(info(*s.cause).cause) +
               (s.evidence.empty() ? "" : " (" + s.evidence + ")");
    return "cause not recognized" + (s.term.empty() ? std::string() : ": " + s.term);
}

std::string rgb(const glm::dvec3& v) {
    char text[96];
    std::snprintf(text, sizeof text, "(%.3g, %.3g, %.3g)", v.x, v.y, v.z);
    return text;
}

std::string worstPixelLine(const LabWorstPixel& w) {
    return "worst pixel " + std::to_string(w.x) + "," + std::to_string(w.y) + ": yours " + rgb(w.solution) +
           ", the reference's " + rgb(w.reference) + (w.accountedBy.empty() ? "" : "; " + w.accountedBy);
}

// A failed state's worst pixel in the report: the reference's terms there beside the solution's value.
void writeWorstPixel(std::ostringstream& md, const LabWorstPixel& w) {
    const LabPixelTerms& t = w.terms;
    md << "Worst pixel " << w.x << "," << w.y << " (from the top left): yours " << rgb(w.solution)
       << ", the reference's " << rgb(w.reference) << ".";
    if (!w.accountedBy.empty())
        md << " " << char(std::toupper(static_cast<unsigned char>(w.accountedBy[0])))
           << w.accountedBy.substr(1) << ".";
    md << "\n\n";
    if (!t.hit) {
        md << "The reference sees the background there.\n\n";
        return;
    }
    md << "| term | the reference's value |\n|---|---|\n";
    md << "| N.L | " << t.nDotL << (t.lum ? "" : " (lum = 0: no specular)") << " |\n";
    md << "| distance, attenuation | " << t.distance << ", " << t.attenuation << " |\n";
    md << "| spot factor | " << t.spot << " |\n";
    md << "| ambient | " << rgb(t.ambient) << " |\n";
    md << "| diffuse | " << rgb(t.diffuse) << " |\n";
    md << "| specular | " << rgb(t.specular) << " |\n";
    md << "| total | " << rgb(t.total()) << " |\n\n";
}

// One line per state, then the verdict.
void printStates(const LabGrade& g) {
    for (const LabStateGrade& s : g.states) {
        std::string name = s.state + (s.diagnostic ? " (diagnostic)" : "");
        std::printf("%s  %-40s %7s off", s.pass ? "PASS" : "FAIL", name.c_str(),
                    percent(s.difference.shareOff).c_str());
        if (!s.pass) std::printf("   %s", causeText(s).c_str());
        std::printf("\n");
        if (!s.pass && s.worst) std::printf("      %s\n", worstPixelLine(*s.worst).c_str());
    }
}

// The folder's likeliest cause over its failed states: the one most of them name.
std::string overallCause(const LabGrade& g) {
    std::map<std::string, int> votes;
    for (const LabStateGrade& s : g.states)
        if (!s.pass)
            ++votes[s.nonFinite ? "writes NaN or infinity"
                    : s.cause   ? info(*s.cause).name
                                : "not recognized"];
    std::string best;
    int most = 0;
    for (const auto& [cause, n] : votes)
        if (n > most) most = n, best = cause;
    return best;
}

size_t passedStates(const LabGrade& g) {
    size_t n = 0;
    for (const LabStateGrade& s : g.states)
        n += s.pass;
    return n;
}

void writeReport(const std::filesystem::path& dir, const GradeOptions& options, const LabGrade& g,
                 const Entry& entry) {
    makeOutputFolder(dir.string(), "--out");
    std::ostringstream md;
    // The folder's name and the errors are the student's text: shown as written, never as markup.
    md << "# phonglab grade: " << markdownText(g.dir) << "\n\n";
    md << "Scene " << markdownText(options.scenePath) << ", " << options.width << "x" << options.height
       << ". ";
    if (!g.errors.empty()) {
        // In a fence: no backtick of theirs may close it, no control character reaches a terminal that
        // shows the file.
        std::string quoted;
        for (size_t at = 0; at < g.errors.size();) {
            size_t end = std::min(g.errors.find('\n', at), g.errors.size());
            std::string line = printable(std::string_view(g.errors).substr(at, end - at));
            std::replace(line.begin(), line.end(), '`', '\'');
            quoted += line + "\n";
            at = end + 1;
        }
        md << "**Not graded**: " << markdownText(firstErrorReason(g, entry.shaders)) << "\n\n```\n"
           << quoted << "```\n";
    } else {
        md << (g.pass ? "**PASS**, matching " : "**FAIL**; nearest interpretation: ")
           << describe(g.interpretation, g.bonus) << ".\n\n";
        md << "Graded " << markdownText((std::filesystem::path(entry.shaders) / kLabVertexFile).string())
           << " and " << markdownText(entry.fragmentFile) << ".\n\n";
        if (!g.inferred.empty()) {
            md << "Inferred from how the shaders use them (override with `--uniform` or " << kLabUniformsFile
               << "):\n\n";
            for (const std::string& u : g.inferred)
                md << "- " << markdownText(u) << "\n";
            md << "\n";
        }
        if (!g.unfilled.empty()) {
            md << "Uniforms phonglab could not fill (they stay 0):\n\n";
            for (const std::string& u : g.unfilled)
                md << "- " << markdownText(u) << "\n";
            md << "\n";
        }
        md << "A pixel is off where a channel differs from the reference by more than " << kLabAbsolute
           << " + " << kLabRelative << " x the reference; a state passes with at most "
           << percent(kLabShareOff) << " of its pixels off.\n\n";
        md << "| state | result | pixels off | largest difference | cause |\n|---|---|---|---|---|\n";
        for (const LabStateGrade& s : g.states)
            md << "| " << s.state << (s.diagnostic ? " (diagnostic)" : "") << " | "
               << (s.pass ? "PASS" : "FAIL") << " | " << percent(s.difference.shareOff) << " | "
               << s.difference.maxError << " | " << (s.pass ? "" : causeText(s)) << " |\n";
        md << "\nEach state: the solution's frame, the reference, and where they differ (red to yellow).\n\n";
        std::vector<OutputFile> files;
        int index = 1;
        for (const LabStateGrade& s : g.states) {
            char prefix[16];
            std::snprintf(prefix, sizeof prefix, "%02d-", index++);
            const std::string base = prefix + reportSlug(s.state);
            files.push_back({(dir / (base + "-solution.png")).string(), encodePng(finiteCopy(s.frame))});
            files.push_back({(dir / (base + "-reference.png")).string(), encodePng(s.reference)});
            files.push_back(
                {(dir / (base + "-heat.png")).string(), encodePng(heatMap(s.frame, s.reference))});
            md << "### " << s.state << ": " << (s.pass ? "PASS" : "FAIL") << "\n\n![solution](" << base
               << "-solution.png) ![reference](" << base << "-reference.png) ![difference](" << base
               << "-heat.png)\n\n";
            if (!s.pass && s.worst) writeWorstPixel(md, *s.worst);
        }
        writeFilesAtomically(files);
    }
    const std::string text = md.str();
    writeFilesAtomically(
        {{(dir / "report.md").string(), std::vector<unsigned char>(text.begin(), text.end())}});
}

// A folder's verdict in one phrase: its interpretation, or how many states pass and the likeliest cause.
std::string summary(const LabGrade& g) {
    if (g.pass) return describe(g.interpretation, g.bonus);
    return std::to_string(passedStates(g)) + " of " + std::to_string(g.states.size()) +
           " states pass; likeliest cause: " + overallCause(g);
}

} // namespace

namespace {

std::vector<Entry> entriesOf(const std::vector<std::string>& dirs) {
    std::vector<Entry> out;
    for (const std::string& dir : dirs) {
        const LabSubmission s = findLabShaders(dir);
        if (s.shaders != dir)
            warn(dir + ": grading " + std::filesystem::path(s.shaders).lexically_relative(dir).string() +
                 "/{" + kLabVertexFile + ", " + kLabFragmentFile +
                 (s.bonus ? std::string(", ") + kLabBonusFragmentFile : "") + "}");
        out.push_back({dir, s.shaders, kLabFragmentFile});
        if (s.bonus) out.push_back({dir + " (bonus)", s.shaders, kLabBonusFragmentFile});
    }
    return out;
}

// Reports are never written through a link inside a graded folder (a student may plant one there), nor
// where a file stands in the way: one line, before anything is graded.
void checkReportDir(const std::string& reportDir, const std::vector<std::string>& dirs) {
    namespace fs = std::filesystem;
    if (reportDir.empty()) return;
    std::error_code ec;
    const fs::path out = fs::absolute(reportDir, ec).lexically_normal();
    fs::path at;
    for (const fs::path& part : out) {
        at /= part;
        const fs::file_status status = fs::symlink_status(at, ec);
        if (!fs::exists(status)) break;
        if (fs::is_symlink(status))
            for (const std::string& dir : dirs) {
                const fs::path folder = fs::absolute(dir, ec).lexically_normal();
                const std::string rel = at.lexically_relative(folder).string();
                if (!rel.empty() && rel.rfind("..", 0) != 0)
                    throw Error(reportDir + ": --out goes through the link " + at.string() +
                                " inside the graded folder " + dir + "; phonglab does not write through it");
            }
        else if (!fs::is_directory(status))
            throw Error(reportDir + ": --out is a folder for the reports, and " + at.string() + " is a file");
    }
}

// What the JSON and JUnit files and the summary say of one folder.
SolutionRecord recordOf(const Entry& entry, const LabGrade& g) {
    SolutionRecord r;
    r.folder = entry.label;
    r.shaders = entry.shaders;
    r.fragment = entry.fragmentFile;
    r.verdict = !g.errors.empty() ? "ungraded" : g.pass ? "pass" : "fail";
    r.error = g.errors.empty() ? "" : firstErrorReason(g, entry.shaders);
    r.interpretation = g.errors.empty() ? describe(g.interpretation, g.bonus) : "";
    r.summary = g.errors.empty() ? summary(g) : "not graded: " + r.error;
    r.cause = g.errors.empty() && !g.pass ? overallCause(g) : "";
    r.bonus = g.bonus;
    r.inferred = g.inferred;
    r.unfilled = g.unfilled;
    for (const LabStateGrade& s : g.states) {
        StateRecord st;
        st.name = s.state;
        st.diagnostic = s.diagnostic;
        st.pass = s.pass;
        st.shareOff = s.difference.shareOff;
        st.maxError = s.difference.maxError;
        st.cause = s.pass ? "" : s.nonFinite ? "writes NaN or infinity" : s.cause ? info(*s.cause).name : "";
        st.causeText = s.pass ? "" : causeText(s);
        if (!s.pass && s.worst) st.worstPixel = worstPixelLine(*s.worst);
        r.states.push_back(std::move(st));
    }
    return r;
}

std::string joined(const std::vector<std::string>& items, const char* separator) {
    std::string out;
    for (const std::string& s : items)
        out += (out.empty() ? "" : separator) + s;
    return out;
}

} // namespace

int runGrade(const GradeOptions& options) {
    checkReportDir(options.reportDir, options.dirs);
    Scene scene = loadScene(options.scenePath, options.load);
    for (const std::string& w : scene.warnings)
        warn(w);
    // Every folder compiled first, each in a child process, while this one has no other thread (the Vulkan
    // driver starts some).
    const std::vector<Entry> entries = entriesOf(options.dirs);
    std::vector<LabProgram> programs;
    for (const Entry& e : entries)
        programs.push_back(compileLabProgramIsolated(e.shaders, options.frameTimeoutSeconds, e.fragmentFile));
    Context ctx;
    createContext(ctx, options.context);
    LabGrader grader;
    std::vector<LabGrade> grades;
    GradeRecord record;
    record.scene = options.scenePath;
    record.width = options.width;
    record.height = options.height;
    try {
        createLabGrader(grader, ctx, scene, options.width, options.height, options.frameTimeoutSeconds);
        const bool many = entries.size() > 1;
        for (size_t i = 0; i < entries.size(); ++i) {
            const std::string& dir = entries[i].label;
            LabBindings bindings = options.bindings;
            const std::string bindingErrors = addFolderLabBindings(bindings, entries[i].shaders);
            LabProgram& program = programs[i];
            if (!bindingErrors.empty()) program.errors = bindingErrors + program.errors;
            LabGrade g = gradeLabProgram(grader, program, bindings);
            g.dir = dir;
            // The folder's name and everything quoted from it reach the terminal escaped (untrusted_text.h).
            const std::string shown = printable(dir);
            if (!g.inferred.empty()) warn(dir + ": inferred: " + joined(g.inferred, "; "));
            if (!g.unfilled.empty()) warn(dir + ": uniforms left at 0: " + joined(g.unfilled, ", "));
            if (!g.errors.empty()) {
                printErrorLines(g.errors, entries[i].shaders);
                std::printf("FAIL  %s: not graded: %s\n", shown.c_str(),
                            printable(firstErrorReason(g, entries[i].shaders)).c_str());
            } else if (many) {
                std::printf("%s  %s: %s\n", g.pass ? "PASS" : "FAIL", shown.c_str(), summary(g).c_str());
            } else {
                printStates(g);
                std::printf("%s  %s: %s %s\n", g.pass ? "PASS" : "FAIL", shown.c_str(),
                            g.pass ? "matches" : "nearest interpretation:",
                            describe(g.interpretation, g.bonus).c_str());
            }
            record.solutions.push_back(recordOf(entries[i], g));
            if (!options.reportDir.empty()) {
                std::filesystem::path out = options.reportDir;
                if (many) out /= reportFolder(dir, grades.size());
                writeReport(out, options, g, entries[i]);
            }
            g.states.clear(); // the frames are written; keep the verdicts only
            grades.push_back(std::move(g));
        }
    } catch (const LabFrameTimeout& e) {
        // The device is still drawing the endless frame: it can be neither waited on nor destroyed.
        std::fprintf(stderr, "phonglab: %s; grading stops here\n", printable(e.what()).c_str());
        std::fflush(nullptr);
        std::_Exit(1);
    } catch (...) {
        destroyLabGrader(grader);
        destroyContext(ctx);
        throw;
    }
    destroyLabGrader(grader);
    destroyContext(ctx);
    checkValidation(ctx);
    bool all = true;
    for (const LabGrade& g : grades)
        all = all && g.pass;
    if (entries.size() > 1)
        std::printf("%zu of %zu solutions pass\n", record.passed(), record.solutions.size());
    writeGradeResults(record, options.jsonPath, options.junitPath,
                      entries.size() > 1 ? options.reportDir : std::string());
    return all ? 0 : 1;
}

} // namespace pl
