#include "file_replace.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

namespace gtri_plugin {

namespace {

std::string system_error(const std::string& what, const std::string& path, int err) {
    return what + " \"" + path + "\": " + std::strerror(err);
}

// The file a path names: a symbolic link's target (so that the link is kept),
// else the path itself.
std::string resolved(const std::string& path) {
    struct stat st;
    if (lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
        char buf[PATH_MAX];
        if (realpath(path.c_str(), buf)) return buf;
    }
    return path;
}

std::string directory_of(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

// write() until every byte is out, through interruptions and short writes.
bool write_all(int fd, const uint8_t* data, size_t size, int& err) {
    while (size > 0) {
        const ssize_t n = ::write(fd, data, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            err = errno;
            return false;
        }
        if (n == 0) {
            err = EIO;
            return false;
        }
        data += n;
        size -= size_t(n);
    }
    return true;
}

bool write_in_place(const std::string& path, const uint8_t* data, size_t size, std::string& error) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        error = system_error("cannot open", path, errno);
        return false;
    }
    int err = 0;
    const bool wrote = write_all(fd, data, size, err);
    if (::close(fd) != 0 && wrote) err = errno;
    if (!wrote || err) {
        error = system_error("could not write", path, err);
        return false;
    }
    return true;
}

}  // namespace

std::string target_problem(const std::string& path) {
    if (path.empty()) return "no file name given";
    const std::string target = resolved(path);
    struct stat st;
    if (stat(target.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode)) return "\"" + path + "\" is a directory";
        if (!S_ISREG(st.st_mode)) return access(target.c_str(), W_OK) == 0 ? "" : system_error("cannot write", path, errno);
    }
    const std::string dir = directory_of(target);
    if (access(dir.c_str(), W_OK | X_OK) != 0) return system_error("cannot create a file in", dir, errno);
    return "";
}

bool write_file_replacing(const std::string& path, const uint8_t* data, size_t size, std::string& error) {
    const std::string target = resolved(path);
    struct stat st;
    const bool exists = stat(target.c_str(), &st) == 0;
    if (exists && !S_ISREG(st.st_mode)) return write_in_place(target, data, size, error);

    // A name of our own beside the target (same filesystem, so the rename is
    // atomic), created exclusively with the usual mode (the umask applies).
    static std::atomic<unsigned> counter{0};
    const size_t slash = target.find_last_of('/');
    const std::string dir = directory_of(target);
    const std::string base = slash == std::string::npos ? target : target.substr(slash + 1);
    std::string temp;
    int fd = -1;
    for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
        temp = (dir == "/" ? "" : dir) + "/." + base + "." + std::to_string(getpid()) + "-" +
               std::to_string(counter.fetch_add(1)) + ".gtri-tmp";
        fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) {
        error = system_error("cannot create a temporary file for", path, errno);
        return false;
    }
    int err = 0;
    bool ok = write_all(fd, data, size, err);
    // The old file's permissions carry over to the new one.
    if (ok && exists && fchmod(fd, st.st_mode & 07777) != 0) ok = false, err = errno;
    // On disk before the rename: a crash then leaves the old file or the new, never an empty one.
    if (ok && fsync(fd) != 0) ok = false, err = errno;
    if (::close(fd) != 0 && ok) ok = false, err = errno;
    if (ok && rename(temp.c_str(), target.c_str()) != 0) ok = false, err = errno;
    if (!ok) {
        unlink(temp.c_str());
        error = system_error("could not write", path, err);
        return false;
    }
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        fsync(dfd);  // the rename itself on disk; a failure here loses nothing
        ::close(dfd);
    }
    return true;
}

}  // namespace gtri_plugin
