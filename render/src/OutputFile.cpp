// SPDX-License-Identifier: MIT
#include "plume/render/OutputFile.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <system_error>

#include "plume/Error.h"
#include "plume/cache/CheckedWrite.h"

namespace plume::render {

namespace fs = std::filesystem;

namespace {

std::string reason(int err) {
    return std::generic_category().message(err);
}

fs::path folderOf(const fs::path& path) {
    return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

/// Opens a new file `.STEM.PID-N.tmp` in `folder` (hidden: a folder series skips it); -1 with
/// errno set when it cannot.
int createUnique(const fs::path& folder, std::string stem, fs::path& made) {
    static std::atomic<unsigned> counter{0};
    if (stem.size() > 120) stem.resize(120);  // room for the suffix within NAME_MAX
    for (int attempt = 0; attempt < 100; ++attempt) {
        made = folder / ("." + stem + "." + std::to_string(::getpid()) + "-" +
                         std::to_string(counter++) + ".tmp");
        const int fd = ::open(made.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    return -1;  // errno is EEXIST
}

}  // namespace

void writeFileAtomically(const fs::path& path, std::string_view bytes, const std::string& what) {
    const std::string head = "cannot write " + what + " " + path.string() + ": ";
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw plume::Error(head + "is a folder");
    fs::path tmp;
    const int fd = createUnique(folderOf(path), path.filename().string(), tmp);
    if (fd < 0) throw plume::Error(head + reason(errno));
    auto fail = [&](const std::string& why, bool open) {
        if (open) ::close(fd);
        ::unlink(tmp.c_str());
        throw plume::Error(head + why);
    };
    if (const auto f = cache::writeChecked(fd, {bytes})) {
        if (std::string_view(f->call) == "size")
            fail("short write: " + std::to_string(f->onDisk) + " of " +
                     std::to_string(f->expected) + " bytes on disk",
                 true);
        fail(f->error ? reason(f->error) : "the write made no progress", true);
    }
    if (::close(fd) != 0) fail(reason(errno), false);
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail(reason(errno), false);
}

std::optional<std::string> cannotCreateIn(const fs::path& folder) {
    fs::path probe;
    const int fd = createUnique(folder, "plume-probe", probe);
    if (fd < 0) return reason(errno);
    ::close(fd);
    if (::unlink(probe.c_str()) != 0) return reason(errno);
    return std::nullopt;
}

}  // namespace plume::render
