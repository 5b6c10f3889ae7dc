// SPDX-License-Identifier: MIT
#include "AtomicFile.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <random>
#include <sstream>

#include "plume/kernels/HugePages.h"

namespace plume::cache {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kTmpMarker = ".tmp.";

std::string uniqueSuffix() {
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    std::ostringstream s;
    s << kTmpMarker << ::getpid() << '.' << counter++ << '.' << std::hex << rd();
    return s.str();
}

/// The OS's reason, in the cache's words where a user acts on it.
std::string reason(int err, const fs::path& where) {
    if (err == ENOSPC || err == EDQUOT)
        return "no space left on the device (" + where.string() + ")";
    if (err == EROFS) return "the file system is read-only (" + where.string() + ")";
    if (err == 0) return "short write (" + where.string() + ")";
    return std::string(std::strerror(err)) + " (" + where.string() + ")";
}

[[noreturn]] void fail(const fs::path& target, const std::string& what, int err,
                       const fs::path& where) {
    throw CacheWriteError(
        target.string() + ": cannot write the cache entry: " + what + ": " + reason(err, where),
        err);
}

void syncFolder(const fs::path& folder) {
    const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;  // best effort: the entry itself is synced
    (void)::fsync(fd);
    ::close(fd);
}

}  // namespace

void publishAtomically(const fs::path& target, std::initializer_list<std::string_view> parts) {
    const fs::path folder = target.parent_path();
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) fail(target, "cannot create the cache folder", ec.value(), folder);
    const fs::path tmp = target.string() + uniqueSuffix();
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) fail(target, "cannot create a temporary file", errno, folder);
    struct Cleanup {  // until the rename: the temporary goes on any failure
        const fs::path& tmp;
        int fd;
        bool published = false;
        ~Cleanup() {
            if (fd >= 0) ::close(fd);
            if (!published) ::unlink(tmp.c_str());
        }
    } cleanup{tmp, fd};
    (void)::flock(fd, LOCK_EX | LOCK_NB);  // held until close: removeStaleTemporaries skips it
    if (const auto f = writeChecked(fd, parts)) {
        if (std::string_view(f->call) == "size")
            throw CacheWriteError(
                target.string() + ": cannot write the cache entry: " + std::to_string(f->onDisk) +
                    " bytes on disk, " + std::to_string(f->expected) + " written",
                EIO);
        fail(target, f->call, f->error, tmp);
    }
    const int closed = ::close(fd);
    cleanup.fd = -1;
    if (closed != 0) fail(target, "close", errno, tmp);
    if (::rename(tmp.c_str(), target.c_str()) != 0) fail(target, "rename", errno, target);
    cleanup.published = true;
    syncFolder(folder);
}

ReadOnlyFile::ReadOnlyFile(const fs::path& path)
    : mFd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)) {
    if (mFd < 0) return;
    struct stat st {};
    if (::fstat(mFd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(mFd);
        throw plume::Error("not a regular file");
    }
    mSize = std::uint64_t(st.st_size);
}

ReadOnlyFile::~ReadOnlyFile() {
    if (mFd >= 0) ::close(mFd);
}

std::optional<std::string> readWholeFile(const fs::path& path) {
    const ReadOnlyFile file(path);
    if (file.fd() < 0) return std::nullopt;
    const int fd = file.fd();
    std::string bytes;
    kernels::detail::resizeHuge(bytes, std::size_t(file.size()));
    std::size_t at = 0;
    while (at < bytes.size()) {
        const ssize_t r = ::read(fd, bytes.data() + at, bytes.size() - at);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) throw plume::Error(std::string("read failed: ") + std::strerror(errno));
        if (r == 0) break;  // shrank while read: the envelope check reports it
        at += std::size_t(r);
    }
    bytes.resize(at);
    return bytes;
}

bool isTemporaryName(std::string_view fileName) {
    return fileName.find(kTmpMarker) != std::string_view::npos;
}

std::size_t removeStaleTemporaries(const fs::path& folder, std::chrono::seconds minAge) {
    std::size_t removed = 0;
    std::error_code ec;
    const auto now = fs::file_time_type::clock::now();
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::path p = it->path();
        if (!isTemporaryName(p.filename().string())) continue;
        std::error_code e2;
        const auto mtime = fs::last_write_time(p, e2);
        if (e2 || now - mtime < minAge) continue;
        const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
        if (fd < 0) continue;
        if (::flock(fd, LOCK_EX | LOCK_NB) == 0)
            removed += ::unlink(p.c_str()) == 0;  // no live writer
        ::close(fd);
    }
    return removed;
}

}  // namespace plume::cache
