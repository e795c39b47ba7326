#pragma once
// Reading files that someone else wrote: scenes, the files they name, images given to `diff`, the pipeline
// cache. Every size is checked against the bytes really there before anything is allocated, and a file a
// scene names must lie inside the folder it is allowed to read from (docs/security.md).
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pl {

// The largest file phonglab reads whole: a scene, a buffer or image it names, an image given to `diff`.
constexpr uint64_t kMaxInputFileBytes = uint64_t(1) << 30;

// The bytes of a regular file of at most maxBytes. Throws pl::Error("PATH: problem") for a folder, a device,
// a FIFO, a file over the limit or one that cannot be read; never blocks on a FIFO.
// With noFollow, a path whose last component is a link is refused (it was resolved without one: a link put
// there since is someone changing the folder under us).
std::vector<unsigned char> readUntrustedFile(const std::string& path, uint64_t maxBytes = kMaxInputFileBytes,
                                             bool noFollow = false);

// The files read through readUntrustedFile while one of these lives, by identity (device and inode, so that
// any path to the same file matches): render --out-dir writes no output over one of them. One at a time.
struct InputRecorder {
    std::map<std::pair<uint64_t, uint64_t>, std::string> files; // (device, inode) -> the path it was read by
    InputRecorder();
    ~InputRecorder();
    InputRecorder(const InputRecorder&) = delete;
    InputRecorder& operator=(const InputRecorder&) = delete;
};

// The identity of the file at `path` itself (a link's own, not its target's); false where there is none.
bool fileIdentity(const std::string& path, std::pair<uint64_t, uint64_t>& id);

// The folder that files named by a scene must lie in: `root` made absolute and with its links resolved.
// Throws pl::Error when it does not exist.
std::string confinementRoot(const std::string& root);

// Resolves `reference` (already percent-decoded), as written in a scene that lies in `sceneDir`, to a path
// inside `root`. Returns the resolved path, or sets `problem` to why it is refused: an absolute path, a URI
// scheme such as `file:`, a `..` that leaves the root, a link that points out of it, a missing file.
// `folder` names the root in those reasons.
std::string resolveInside(const std::string& root, const std::string& sceneDir, const std::string& reference,
                          std::string& problem, const char* folder = "the scene's folder");

// The bytes of the file `name` in a folder someone else filled (a student's solution): confined to the
// folder as a scene's files are (no link out of it, no folder, FIFO or device), at most maxBytes. Throws
// pl::Error("DIR/NAME: problem"), the problem saying what the file really is.
std::vector<unsigned char> readFileInFolder(const std::string& dir, const std::string& name,
                                            uint64_t maxBytes);

// Percent-decoding of a URI reference; false for a malformed escape or an encoded NUL.
bool percentDecode(const std::string& in, std::string& out);

// a * b and a + b, or false where they do not fit in 64 bits.
inline bool mulFits(uint64_t a, uint64_t b, uint64_t& out) {
    return !__builtin_mul_overflow(a, b, &out);
}
inline bool addFits(uint64_t a, uint64_t b, uint64_t& out) {
    return !__builtin_add_overflow(a, b, &out);
}

} // namespace pl
