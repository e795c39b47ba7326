#!/usr/bin/env python3
"""The layering of docs/architecture.md, checked from the sources: every include in engine/ points to its own
folder or one below it (core < shaderc < vulkan < scene < render, reference < lab), engine/ never includes
tools/, and no two modules (a .h and its .cpp) need each other, directly or around a longer cycle. tools/ has
one folder per program: in tools/phonglab/ includes point down (support < commands, viewer < cli < main.cpp),
one command's folder never includes another's and the viewer no command; tools/raw/ and tools/shaderc/
include engine/ alone; nothing else in tools/ is C++. No
function in engine/ or tools/ is longer than 120 lines, whatever its signature starts with (tools/raw/raw_vulkan.cpp
aside: the standalone floor the benchmarks compare with is one main on purpose). And docs/architecture.md names
every source file and script.

usage: test_layers.py SOURCE_DIR
"""
import re
import sys
from pathlib import Path

ROOT = Path(sys.argv[1]).resolve()
ENGINE = ROOT / "engine"
# A folder may include its own files and those of any folder of a lower level; two folders of one level
# do not include each other.
LEVEL = {"core": 0, "shaderc": 1, "vulkan": 2, "scene": 3, "render": 4, "reference": 4, "lab": 5}
INCLUDE = re.compile(r'^\s*#include "([^"]+)"', re.M)


def includes(path):
    return INCLUDE.findall(path.read_text())


# tools/phonglab/'s folders, by level; main.cpp sits above them all. An include there is an engine folder's
# or one of these.
PROGRAM = ROOT / "tools" / "phonglab"
PROGRAM_LEVEL = {"support": 0, "commands": 1, "viewer": 1, "cli": 2, "": 3}


def tool_problems():
    """Includes in tools/ that run up, sideways between commands, or out of a program's folder."""
    problems = []
    programs = {p.name for p in (ROOT / "tools").iterdir() if p.is_dir()} - {"scripts"}
    for name in sorted(programs - {"phonglab", "raw", "shaderc"}):
        problems.append(f"tools/{name}/ is not a program docs/architecture.md and test_layers.py know")
    loose = sorted(p.name for p in (ROOT / "tools").iterdir() if p.suffix in (".h", ".cpp"))
    if loose:
        problems.append(f"C++ files directly in tools/, not in a program's folder: {', '.join(loose)}")
    for path in sorted((ROOT / "tools").rglob("*")):
        if path.suffix not in (".h", ".cpp"):
            continue
        inside = path.relative_to(PROGRAM).parts if PROGRAM in path.parents else None
        folder = inside[0] if inside and len(inside) > 1 else ""
        for target in includes(path):
            parts = target.split("/")
            if parts[0] in LEVEL and len(parts) == 2:
                continue  # engine/ is below every program
            where = f"{path.relative_to(ROOT)}: #include \"{target}\""
            if inside is None:
                problems.append(f"{where}: tools/raw/ and tools/shaderc/ include engine/ alone")
            elif parts[0] not in PROGRAM_LEVEL or parts[0] == "":
                problems.append(f"{where} is neither an engine folder's nor one of tools/phonglab/'s")
            elif parts[0] != folder and PROGRAM_LEVEL[parts[0]] >= PROGRAM_LEVEL[folder]:
                problems.append(f"{where}, which is not below {folder or 'main.cpp'}")
            elif parts[0] == folder == "commands" and parts[1] != inside[1]:
                problems.append(f"{where}: one command's folder includes another's")
    return problems


MAX_FUNCTION_LINES = 120
SIGNATURE = re.compile(r"^[A-Za-z]")
NOT_A_FUNCTION = ("namespace", "struct", "class", "enum", "using", "#", "//", "extern")
TEMPLATE = re.compile(r"^template\s*<[^>]*>\s*")


def is_signature(line):
    """A line that starts a function: in column 0, a '(' before any '=' (a constant's initializer is no
    function), whatever comes before the name (`const T&`, `static`, `constexpr`, `template <...>`)."""
    line = TEMPLATE.sub("", line)
    if not SIGNATURE.match(line) or line.startswith(NOT_A_FUNCTION) or "(" not in line:
        return False
    return "=" not in line or line.index("(") < line.index("=")


def long_functions():
    """Functions longer than MAX_FUNCTION_LINES, from their signature (which starts in column 0, as
    clang-format leaves every function outside a class) to the closing brace in column 0."""
    found = []
    files = sorted(ENGINE.rglob("*.cpp")) + sorted(ENGINE.rglob("*.h")) + sorted((ROOT / "tools").rglob("*.cpp")) \
        + sorted((ROOT / "tools").rglob("*.h"))
    for path in files:
        if path.name == "raw_vulkan.cpp":
            continue
        lines = path.read_text().split("\n")
        start = candidate = None
        for i, line in enumerate(lines):
            if start is None:
                if candidate is None and is_signature(line):
                    candidate = i
                if candidate is not None:
                    if line.endswith("{"):
                        start, candidate = candidate, None
                    elif line.endswith(";") or line.endswith("}"):
                        candidate = None
            elif line in ("}", "};"):
                length = i - start + 1
                if length > MAX_FUNCTION_LINES:
                    found.append(f"{path.relative_to(ROOT)}:{start + 1}: {lines[start][:60]}... is {length} lines, "
                                 f"over {MAX_FUNCTION_LINES}")
                start = None
    return found


def unnamed_in_architecture():
    """Every source file and script of engine/ and tools/ is named in docs/architecture.md: by its path, by its
    module (`engine/lab/lab_grade.*`), or by its file name in its folder's row."""
    doc = (ROOT / "docs" / "architecture.md").read_text()
    missing = []
    for folder in (ENGINE, ROOT / "tools"):
        for path in sorted(folder.rglob("*")):
            if path.suffix not in (".h", ".cpp", ".py", ".sh", ".vert", ".frag") or not path.is_file():
                continue
            relative = path.relative_to(ROOT)
            names = {str(relative), str(relative.with_suffix("")) + ".*", f"`{path.name}`"}
            parts = path.relative_to(folder).parts
            for k in range(len(parts) - 1):  # as a folder's row names it: `cli/options.*`
                inside = Path(*parts[k:])
                names |= {f"`{inside}`", f"`{inside.with_suffix('')}.*`"}
            if any(n in doc for n in names):
                continue
            missing.append(f"{relative} is not named in docs/architecture.md")
    return missing


def main():
    problems = []
    folders = {p.name for p in ENGINE.iterdir() if p.is_dir()}
    for name in sorted(folders - set(LEVEL)):
        problems.append(f"engine/{name}/ has no level in test_layers.py (docs/architecture.md names each)")
    loose = sorted(p.name for p in ENGINE.iterdir() if p.is_file())
    if loose:
        problems.append(f"files directly in engine/, not in a layer's folder: {', '.join(loose)}")

    graph = {}  # module "folder/stem" -> modules it includes
    for path in sorted(ENGINE.rglob("*")):
        if path.suffix not in (".h", ".cpp"):
            continue
        folder = path.parent.name
        module = f"{folder}/{path.stem}"
        graph.setdefault(module, set())
        for target in includes(path):
            if target.startswith("../../shaders/"):
                continue  # the C++/GLSL shared structs: the layer below engine/
            parts = target.split("/")
            if len(parts) != 2 or parts[0] not in LEVEL:
                problems.append(f"{path.relative_to(ROOT)}: #include \"{target}\" is not an engine folder's")
                continue
            other = parts[0]
            if other != folder and LEVEL.get(other, 99) >= LEVEL.get(folder, -1):
                problems.append(f"{path.relative_to(ROOT)}: includes {target}, which is not below {folder}/")
            target_module = f"{other}/{Path(parts[1]).stem}"
            if target_module != module:
                graph[module].add(target_module)

    # Cycles between modules: a depth-first search that reports each back edge's cycle once.
    state, stack, cycles = {}, [], set()

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == "open":
                cycle = stack[stack.index(n):]
                cycles.add(" -> ".join(cycle + [n]))
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m)
    problems += [f"modules need each other: {c}" for c in sorted(cycles)]

    problems += tool_problems()
    problems += long_functions()
    problems += unnamed_in_architecture()

    for p in problems:
        print("FAIL " + p)
    print(f"{len(graph)} modules in {len(folders)} folders: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
