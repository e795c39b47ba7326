#pragma once
// Outputs that are whole or absent, even with many processes writing the same paths at once.
#include <string>
#include <vector>

namespace pl {

struct OutputFile {
    std::string path;
    std::vector<unsigned char> bytes;
};

// Writes each file to a temporary of its own beside its target (a name no other process shares), and only
// when all are written renames them into place. On failure it removes its own temporaries, and of the files
// already renamed only those still its own, never a file another process put there. Throws
// pl::Error("PATH: cannot be written (why)").
void writeFilesAtomically(const std::vector<OutputFile>& files);

// The folder `dir` for outputs, made when missing (as --out-dir and grade's --out make theirs); a path that
// is something else is pl::Error("DIR: OPTION names something that is not a folder"), one that cannot be made
// pl::Error("DIR: the folder cannot be made (why)").
void makeOutputFolder(const std::string& dir, const std::string& option);

} // namespace pl
