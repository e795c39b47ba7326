// phonglab: the command line (README.md, "Using it"). main picks the command; each command family has its
// file in tools/phonglab/cli/, and the parser and the options they share are tools/phonglab/cli/options.h.
#include "cli/commands.h"
#include "cli/options.h"
#include "core/error.h"
#include "core/untrusted_text.h"

#include <cstdio>
#include <cstring>
#include <map>
#include <string>

namespace {

const char* kMainHelp = R"(usage: phonglab COMMAND [options]

commands:
  render SCENE --out F.png [--float F.pfm]    headless render on the chosen Vulkan device
  view [SCENE]                                the desktop viewer (default scenes/lab08.gltf)
  compare SCENE --out F.png                   flat, smooth and noperspective side by side, with differences
  reference SCENE --float F.pfm [--out F.png] the CPU reference renderer, double precision
  explain SCENE --pixel X,Y [--json]          one pixel's color taken apart in the lab's terms
  bench [SCENE...] --out DIR [--quick]       what accuracy costs in time: report.json, report.md, pareto.svg
  diff A B [--max-diff N] [--max-pixels N]    fuzzy image comparison (PNG or PFM)
  info                                        Vulkan devices, the one chosen, the features used
  grade DIR... [--out REPORT_DIR]             a lab solution's shaders against the lab's reference

Run 'phonglab COMMAND --help' for a command's options.
)";

} // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
        !std::strcmp(argv[1], "help")) {
        std::printf("%s", kMainHelp);
        return argc < 2 ? 2 : 0;
    }
    static const std::map<std::string, int (*)(int, char**)> commands = {
        {"render", pl::cli::render},   {"reference", pl::cli::reference}, {"diff", pl::cli::diff},
        {"info", pl::cli::info},       {"compare", pl::cli::compare},     {"view", pl::cli::view},
        {"explain", pl::cli::explain}, {"bench", pl::cli::bench},         {"grade", pl::cli::grade},
    };
    std::string command = argv[1];
    auto it = commands.find(command);
    if (it == commands.end()) {
        std::fprintf(stderr, "phonglab: unknown command '%s' (see phonglab --help)\n", command.c_str());
        return 2;
    }
    try {
        return it->second(argc - 2, argv + 2);
    } catch (const pl::cli::Usage& e) {
        std::fprintf(stderr, "phonglab: %s: %s (see phonglab %s --help)\n", command.c_str(),
                     pl::printable(e.what()).c_str(), command.c_str());
        return 2;
    } catch (const pl::Error& e) {
        std::fprintf(stderr, "phonglab: %s\n", pl::printable(e.what()).c_str());
        return 1;
    } catch (const std::bad_alloc&) {
        // Every size a file declares is checked before it is allocated; this is the machine's own limit.
        std::fprintf(stderr, "phonglab: %s: out of memory\n", command.c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "phonglab: %s: internal error (%s)\n", command.c_str(), e.what());
        return 1;
    }
}
