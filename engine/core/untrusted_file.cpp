#include "core/untrusted_file.h"
#include "core/huge_pages.h"
#include "core/error.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <mutex>
#include <sys/stat.h>
#include <unistd.h>

namespace pl {
namespace {

// A size as people read it: in MiB or KiB where it is a whole number of them, else in bytes.
std::string sizeText(uint64_t bytes) {
    if (bytes >= (1u << 20) && bytes % (1u << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
    if (bytes >= (1u << 10) && bytes % (1u << 10) == 0) return std::to_string(bytes >> 10) + " KiB";
    return std::to_string(bytes) + " bytes";
}

// True when `path` is `root` or lies below it; both absolute and lexically normal.
bool isWithin(const std::filesystem::path& path, const std::filesystem::path& root) {
    auto p = path.begin();
    for (auto r = root.begin(); r != root.end(); ++r, ++p) {
        if (r->empty()) continue; // a trailing separator
        if (p == path.end() || *p != *r) return false;
    }
    return true;
}

std::mutex recorderMutex;
InputRecorder* recorder = nullptr;

} // namespace

InputRecorder::InputRecorder() {
    std::lock_guard<std::mutex> lock(recorderMutex);
    recorder = this;
}

InputRecorder::~InputRecorder() {
    std::lock_guard<std::mutex> lock(recorderMutex);
    if (recorder == this) recorder = nullptr;
}

bool fileIdentity(const std::string& path, std::pair<uint64_t, uint64_t>& id) {
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0) return false;
    id = {uint64_t(st.st_dev), uint64_t(st.st_ino)};
    return true;
}

std::vector<unsigned char> readUntrustedFile(const std::string& path, uint64_t maxBytes, bool noFollow) {
    // O_NONBLOCK: opening a FIFO must not wait for a writer; the type check below then refuses it.
    int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | (noFollow ? O_NOFOLLOW : 0));
    if (fd < 0) throw Error(path + ": cannot be opened (" + std::strerror(errno) + ")");
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) throw Error(path + ": cannot be read (" + std::strerror(errno) + ")");
    if (S_ISDIR(st.st_mode)) throw Error(path + ": is a folder, not a file");
    if (!S_ISREG(st.st_mode)) throw Error(path + ": is not a regular file");
    {
        std::lock_guard<std::mutex> lock(recorderMutex);
        if (recorder) recorder->files.emplace(std::make_pair(uint64_t(st.st_dev), uint64_t(st.st_ino)), path);
    }
    if (uint64_t(st.st_size) > maxBytes)
        throw Error(path + ": is " + sizeText(uint64_t(st.st_size)) + ", over the limit of " +
                    sizeText(maxBytes));
    std::vector<unsigned char> bytes;
    resizeOnHugePages(bytes, size_t(st.st_size)); // a 24 MB model in 12 pages rather than 6,000
    size_t done = 0;
    while (done < bytes.size()) {
        ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw Error(path + ": cannot be read (" + std::strerror(errno) + ")");
        if (n == 0) break; // the file shrank while we read it: keep what is there
        done += size_t(n);
    }
    bytes.resize(done);
    return bytes;
}

std::vector<unsigned char> readFileInFolder(const std::string& dir, const std::string& name,
                                            uint64_t maxBytes) {
    const std::string shown = (std::filesystem::path(dir) / name).string();
    std::error_code ec;
    const std::filesystem::path root = std::filesystem::canonical(dir, ec);
    if (ec) throw Error(dir + ": the folder does not exist");
    if (!std::filesystem::is_directory(root, ec)) throw Error(dir + ": is not a folder");
    std::string problem;
    const std::string path = resolveInside(root.string(), root.string(), name, problem, "its folder");
    if (!problem.empty()) throw Error(shown + ": " + problem);
    try {
        return readUntrustedFile(path, maxBytes, true);
    } catch (const Error& e) {
        // The message names the resolved path; the user knows the file by the name in its folder.
        std::string what = e.what();
        if (what.rfind(path, 0) == 0) what = shown + what.substr(path.size());
        throw Error(what);
    }
}

std::string confinementRoot(const std::string& root) {
    std::error_code ec;
    std::filesystem::path canonical = std::filesystem::canonical(root.empty() ? "." : root, ec);
    if (ec) throw Error(root + ": the asset folder does not exist");
    return canonical.string();
}

bool percentDecode(const std::string& in, std::string& out) {
    out.clear();
    auto hex = [](char c) {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    for (size_t i = 0; i < in.size(); ++i) {
        if (in[i] != '%') {
            out += in[i];
            continue;
        }
        if (i + 2 >= in.size()) return false;
        int hi = hex(in[i + 1]), lo = hex(in[i + 2]);
        if (hi < 0 || lo < 0) return false;
        char c = char(hi * 16 + lo);
        if (c == '\0') return false;
        out += c;
        i += 2;
    }
    return true;
}

std::string resolveInside(const std::string& root, const std::string& sceneDir, const std::string& reference,
                          std::string& problem, const char* folder) {
    namespace fs = std::filesystem;
    problem.clear();
    if (reference.empty()) {
        problem = "is empty";
        return {};
    }
    if (reference.find('\0') != std::string::npos) {
        problem = "holds a NUL character";
        return {};
    }
    // A scheme (`file:`, `http:`) is a colon before any slash; a relative reference has none.
    size_t colon = reference.find(':'), slash = reference.find('/');
    if (colon != std::string::npos && (slash == std::string::npos || colon < slash)) {
        problem = "is a URI with a scheme ('" + reference.substr(0, colon + 1) + "'), not a relative path";
        return {};
    }
    if (reference[0] == '/' || reference[0] == '\\') {
        problem = "is an absolute path";
        return {};
    }
    if (reference.find('\\') != std::string::npos) {
        problem = "holds a backslash, which is not a path separator in a URI";
        return {};
    }
    const fs::path rootPath(root);
    fs::path lexical = (fs::path(sceneDir) / reference).lexically_normal();
    if (!isWithin(lexical, rootPath)) {
        problem = std::string("leaves ") + folder;
        return {};
    }
    std::error_code ec;
    fs::path real = fs::canonical(lexical, ec);
    if (ec) {
        problem = std::string("does not exist in ") + folder;
        return {};
    }
    if (!isWithin(real, rootPath)) {
        problem = std::string("is a link that leaves ") + folder;
        return {};
    }
    if (fs::is_directory(real, ec)) {
        problem = "is a folder, not a file";
        return {};
    }
    if (!fs::is_regular_file(real, ec)) {
        problem = "is not a regular file";
        return {};
    }
    return real.string();
}

} // namespace pl
