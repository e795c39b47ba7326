#include "core/output_files.h"
#include <filesystem>
#include "core/error.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

namespace pl {
namespace {

struct Staged {
    std::string target, temporary;
    dev_t device = 0;
    ino_t inode = 0;
    bool renamed = false;
};

[[noreturn]] void cannotWrite(const std::string& path, int error) {
    throw Error(path + ": cannot be written (" + std::strerror(error) + ")");
}

// The permissions an ordinary new file gets (0666 less the umask); mkstemp's temporaries start at 0600. umask
// can only be read by setting it, process-wide: it is read once (a static's initializer runs on one thread
// while others wait), so that two threads writing files (render's load thread, the viewer's) cannot leave the
// process at umask 0.
mode_t newFileMode() {
    static const mode_t mask = [] {
        const mode_t m = ::umask(0);
        ::umask(m);
        return m;
    }();
    return 0666 & ~mask;
}

Staged stage(const OutputFile& file, mode_t mode) {
    Staged s;
    s.target = file.path;
    std::string name = file.path + ".XXXXXX.partial";
    int fd = ::mkstemps(name.data(), 8);
    if (fd < 0) cannotWrite(file.path, errno);
    s.temporary = name;
    size_t done = 0;
    int error = 0;
    while (done < file.bytes.size() && !error) {
        ssize_t n = ::write(fd, file.bytes.data() + done, file.bytes.size() - done);
        if (n < 0 && errno != EINTR) error = errno;
        if (n > 0) done += size_t(n);
    }
    struct stat st {};
    if (!error && (::fchmod(fd, mode) != 0 || ::fstat(fd, &st) != 0)) error = errno;
    if (::close(fd) != 0 && !error) error = errno;
    if (error) {
        ::unlink(s.temporary.c_str());
        cannotWrite(file.path, error);
    }
    s.device = st.st_dev;
    s.inode = st.st_ino;
    return s;
}

void rollBack(std::vector<Staged>& staged) {
    for (Staged& s : staged) {
        if (!s.renamed) {
            ::unlink(s.temporary.c_str());
            continue;
        }
        struct stat st {};
        if (::stat(s.target.c_str(), &st) == 0 && st.st_dev == s.device && st.st_ino == s.inode)
            ::unlink(s.target.c_str()); // still the file this call wrote
    }
}

} // namespace

void writeFilesAtomically(const std::vector<OutputFile>& files) {
    const mode_t mode = newFileMode();
    std::vector<Staged> staged;
    try {
        for (const OutputFile& f : files)
            staged.push_back(stage(f, mode));
    } catch (...) {
        rollBack(staged);
        throw;
    }
    for (Staged& s : staged) {
        if (::rename(s.temporary.c_str(), s.target.c_str()) != 0) {
            int error = errno;
            rollBack(staged);
            cannotWrite(s.target, error);
        }
        s.renamed = true;
    }
}

void makeOutputFolder(const std::string& dir, const std::string& option) {
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
        throw Error(dir + ": " + option + " names something that is not a folder");
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error(dir + ": the folder cannot be made (" + ec.message() + ")");
}

} // namespace pl
