// SPDX-License-Identifier: MIT
#include "AtomicFile.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "plume/Error.h"

namespace plume::cache {

namespace fs = std::filesystem;

namespace {

std::string uniqueSuffix() {
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    std::ostringstream s;
    s << ".tmp." << ::getpid() << '.' << counter++ << '.' << std::hex << rd();
    return s.str();
}

void syncPath(const fs::path& path, bool directory) {
    const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
    if (fd < 0) {
        if (directory) return;  // best effort for the folder
        throw plume::Error(path.string() + ": cannot reopen to sync: " + std::strerror(errno));
    }
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0 && !directory) throw plume::Error(path.string() + ": fsync failed: " + std::strerror(err));
}

}  // namespace

void publishAtomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw plume::Error(target.parent_path().string() + ": cannot create the cache folder: " + ec.message());
    const fs::path tmp = target.string() + uniqueSuffix();
    try {
        write(tmp);
        syncPath(tmp, false);
        fs::rename(tmp, target);
    } catch (const std::exception& e) {
        fs::remove(tmp, ec);
        throw plume::Error(target.string() + ": cannot write: " + e.what());
    }
    syncPath(target.parent_path(), true);
}

std::string readSmallFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return {};
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

FileLock::FileLock(const fs::path& path) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    mFd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (mFd < 0) throw plume::Error(path.string() + ": cannot open the lock file: " + std::strerror(errno));
    while (::flock(mFd, LOCK_EX) != 0) {
        if (errno != EINTR) {
            const int err = errno;
            ::close(mFd);
            throw plume::Error(path.string() + ": cannot lock: " + std::strerror(err));
        }
    }
}

FileLock::~FileLock() {
    if (mFd >= 0) ::flock(mFd, LOCK_UN), ::close(mFd);
}

}  // namespace plume::cache
