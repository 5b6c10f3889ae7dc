// SPDX-License-Identifier: MIT
#include "OutputGuard.h"

#include <sys/stat.h>

#include <system_error>

#include "plume/Error.h"
#include "plume/render/OutputFile.h"

namespace plume::cli {

namespace fs = std::filesystem;

namespace {

/// `path` made absolute with its folder resolved (links followed, "." and ".." applied), the last
/// name kept as it is: the directory entry that a write through this path creates or replaces.
fs::path entryOf(const fs::path& path) {
    std::error_code ec;
    fs::path p = fs::absolute(path, ec);
    if (ec) p = path;
    if (!p.has_filename()) p = p.parent_path();  // "dir/" names dir
    const fs::path name = p.filename();
    if (name.empty() || name == "." || name == "..") {
        const fs::path w = fs::weakly_canonical(p, ec);
        return ec ? p.lexically_normal() : w;
    }
    const fs::path folder = fs::weakly_canonical(p.parent_path(), ec);
    return (ec ? p.parent_path().lexically_normal() : folder) / name;
}

/// Whether `p` is `root` or lies below it (both resolved, compared name by name).
bool within(const fs::path& p, const fs::path& root) {
    auto i = p.begin();
    for (auto r = root.begin(); r != root.end(); ++r, ++i) {
        if (r->empty()) continue;  // a trailing separator
        if (i == p.end() || *i != *r) return false;
    }
    return true;
}

}  // namespace

OutputGuard::Resolved OutputGuard::resolve(const fs::path& path) {
    Resolved r;
    r.entry = r.target = entryOf(path);
    for (int hops = 0; hops < 40; ++hops) {  // as the kernel's limit; a cycle stops here
        std::error_code ec;
        if (!fs::is_symlink(fs::symlink_status(r.target, ec))) break;
        const fs::path link = fs::read_symlink(r.target, ec);
        if (ec) break;
        r.target = entryOf(link.is_absolute() ? link : r.target.parent_path() / link);
    }
    struct stat st {};
    if (::stat(r.entry.c_str(), &st) == 0)
        r.id = {std::uint64_t(st.st_dev), std::uint64_t(st.st_ino)};
    return r;
}

OutputGuard::OutputGuard(const std::vector<std::string>& inputs, const fs::path& cacheRoot)
    : mCacheRoot(cacheRoot) {
    for (const std::string& f : inputs) mInputs.push_back({f, resolve(f)});
    if (!cacheRoot.empty()) mCache = resolve(cacheRoot);
}

void OutputGuard::refuseInputs(const Output& o) const {
    const Resolved r = resolve(o.path);
    const std::string head = o.flag + " " + o.path.string() + ": refused: " + o.what;
    for (const Input& in : mInputs) {
        const bool samePath = r.entry == in.at.entry || r.entry == in.at.target ||
                              r.target == in.at.entry || r.target == in.at.target;
        const bool sameFile = r.id && in.at.id && *r.id == *in.at.id;
        if (!samePath && !sameFile) continue;
        std::string how;
        if (!samePath)
            how = " (the same file by device and inode: a hard link to it)";
        else if (r.target != r.entry)
            how = " (" + o.path.string() + " is a link to " + r.target.string() + ")";
        throw plume::Error(head + " would overwrite the input " + in.given + how +
                           "; nothing was written");
    }
    if (mCache) {
        const fs::path& root = mCache->target;
        if (within(r.entry, root) || within(r.target, root) || within(r.entry, mCache->entry))
            throw plume::Error(
                head + " would be written inside the cache folder " + mCacheRoot.string() +
                " (the cache's own files): choose a path outside it; nothing was written");
    }
}

void OutputGuard::refuseCollisions(const std::vector<Output>& outputs) {
    std::vector<Resolved> at;
    for (const Output& o : outputs) at.push_back(resolve(o.path));
    for (std::size_t i = 0; i < outputs.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
            if (at[i].entry == at[j].entry || at[i].target == at[j].target ||
                (at[i].id && at[j].id && *at[i].id == *at[j].id))
                throw plume::Error(outputs[i].flag + " " + outputs[i].path.string() +
                                   ": refused: " + outputs[i].what + " would replace " +
                                   outputs[j].what + " (" + outputs[j].flag + " " +
                                   outputs[j].path.string() +
                                   "); give them different names; nothing was written");
}

void OutputGuard::checkFile(const Output& o, bool probe) const {
    refuseInputs(o);
    const std::string head =
        "cannot write " + o.what + " " + o.path.string() + " (" + o.flag + "): ";
    std::error_code ec;
    if (fs::is_directory(o.path, ec)) throw plume::Error(head + "is a folder");
    if (!probe) return;
    const fs::path folder = o.path.has_parent_path() ? o.path.parent_path() : fs::path(".");
    if (const auto why = render::cannotCreateIn(folder)) throw plume::Error(head + *why);
}

void OutputGuard::checkFolder(const Output& o) const {
    refuseInputs(o);
    const std::string head =
        "cannot write " + o.what + " " + o.path.string() + " (" + o.flag + "): ";
    std::error_code ec;
    fs::path given = fs::absolute(o.path, ec);
    if (!given.has_filename()) given = given.parent_path();  // "dir/" names dir
    fs::path existing = given;
    while (!fs::exists(existing, ec) && existing.has_relative_path())
        existing = existing.parent_path();
    if (!fs::is_directory(existing, ec))
        throw plume::Error(head + (existing == given
                                       ? std::string("is a file, not a folder")
                                       : existing.string() + " is a file, not a folder"));
    if (const auto why = render::cannotCreateIn(existing)) throw plume::Error(head + *why);
}

}  // namespace plume::cli
