#pragma once
// phonglab's commands, each a function of its arguments (after the command's name); the exit status is
// theirs.
namespace pl::cli {

// frame_commands.cpp: one frame of a scene, drawn or taken apart
int render(int argc, char** argv);
int reference(int argc, char** argv);
int compare(int argc, char** argv);
int explain(int argc, char** argv);
// inspect_commands.cpp: the device and images
int info(int argc, char** argv);
int diff(int argc, char** argv);
// view_command.cpp, lab_commands.cpp, bench_command.cpp
int view(int argc, char** argv);
int grade(int argc, char** argv);
int bench(int argc, char** argv);

} // namespace pl::cli
