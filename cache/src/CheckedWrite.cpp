// SPDX-License-Identifier: MIT
#include "plume/cache/CheckedWrite.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <mutex>

namespace plume::cache {

namespace {

std::mutex gFaultMutex;
std::optional<testing::WriteFault> gFault;

}  // namespace

std::optional<WriteFailure> writeChecked(int fd, std::initializer_list<std::string_view> parts) {
    const std::optional<testing::WriteFault> fault = [] {
        std::lock_guard lock(gFaultMutex);
        return gFault;
    }();
    std::uint64_t written = 0;
    for (std::string_view bytes : parts) {
        std::size_t at = 0;
        while (at < bytes.size()) {
            std::size_t n = bytes.size() - at;
            if (fault && written + n > fault->afterBytes) {  // the test hook strikes here
                n = fault->afterBytes > written ? std::size_t(fault->afterBytes - written) : 0;
                if (n == 0) {
                    if (fault->kill) ::kill(::getpid(), SIGKILL);
                    return WriteFailure{"write", fault->error};
                }
            }
            const ssize_t r = ::write(fd, bytes.data() + at, n);
            if (r < 0 && errno == EINTR) continue;
            if (r < 0) return WriteFailure{"write", errno};
            if (r == 0) return WriteFailure{"write", 0};
            at += std::size_t(r), written += std::uint64_t(r);
        }
    }
    if (::fsync(fd) != 0) return WriteFailure{"fsync", errno};
    struct stat st {};
    if (::fstat(fd, &st) != 0) return WriteFailure{"fstat", errno};
    if (std::uint64_t(st.st_size) != written)
        return WriteFailure{"size", EIO, std::uint64_t(st.st_size), written};
    return std::nullopt;
}

namespace testing {
void injectWriteFault(std::optional<WriteFault> fault) {
    std::lock_guard lock(gFaultMutex);
    gFault = fault;
}
}  // namespace testing

}  // namespace plume::cache
