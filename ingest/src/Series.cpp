// SPDX-License-Identifier: MIT
#include "Series.h"

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>

#include "H5.h"
#include "Util.h"

namespace plume::ingest::series {

namespace fs = std::filesystem;

namespace {

bool hasWildcard(const std::string& s) {
    return s.find_first_of("*?[") != std::string::npos;
}

// Directory entries that may be member files: anything but folders (a dangling link is kept,
// so a missing member is reported for its step instead of vanishing from the series).
// A folder that cannot be listed (permissions, removed meanwhile) is an error naming it:
// an empty listing would read as "no files" and hide the cause.
std::vector<std::string> filesIn(const fs::path& dir) {
    std::vector<std::string> names;
    std::error_code ec;
    auto fail = [&dir, &ec] {
        throw IngestError(dir.string(), "", std::nullopt,
                          "cannot list the folder: " + ec.message());
    };
    fs::directory_iterator it(dir, ec);
    if (ec) fail();
    for (; it != fs::directory_iterator(); it.increment(ec)) {
        if (ec) fail();
        std::error_code ignored;
        if (it->is_directory(ignored)) continue;
        names.push_back(it->path().filename().string());
    }
    if (ec) fail();
    std::sort(names.begin(), names.end(),
              [](const std::string& a, const std::string& b) { return util::naturalLess(a, b); });
    return names;
}

std::string join(const fs::path& dir, const std::string& name) {
    return dir.empty() ? name : (dir / name).string();
}

}  // namespace

std::string fileName(const std::string& path) {
    return fs::path(path).filename().string();
}

Input classify(const std::string& path) {
    Input in;
    in.given = path;
    const h5::Where where{path, std::nullopt};
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        in.kind = Input::Kind::Folder;
        for (const std::string& name : filesIn(path))
            if (name.front() != '.') in.candidates.push_back(join(path, name));
        if (in.candidates.empty()) where.fail("", "is a folder that holds no files");
        return in;
    }
    if (fs::exists(path, ec) || !hasWildcard(path)) {
        in.candidates = {path};
        return in;
    }
    const fs::path p(path);
    const fs::path dir = p.parent_path();
    if (hasWildcard(dir.string()))
        where.fail("", "wildcards are supported in the file name only, not in folder names");
    if (!dir.empty() && !fs::is_directory(dir, ec))
        where.fail("", "no such folder: " + dir.string());
    in.kind = Input::Kind::Glob;
    const std::string pattern = p.filename().string();
    for (const std::string& name : filesIn(dir.empty() ? fs::path(".") : dir))
        if (fnmatch(pattern.c_str(), name.c_str(), FNM_PERIOD) == 0)
            in.candidates.push_back(join(dir, name));
    if (in.candidates.empty()) where.fail("", "no file matches this pattern");
    return in;
}

std::optional<std::uint64_t> NamePattern::match(const std::string& name) const {
    if (name.size() <= prefix.size() + suffix.size()) return std::nullopt;
    if (name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
    if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return std::nullopt;
    std::uint64_t n = 0;
    const std::string_view digits =
        std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (!util::parseIndex(digits, n)) return std::nullopt;
    return n;
}

std::optional<NamePattern> numberedName(const std::string& name) {
    // The number is in the stem: extensions like .h5 and .hdf5 carry digits of their own.
    const auto dot = name.rfind('.');
    const std::size_t stem = dot == std::string::npos || dot == 0 ? name.size() : dot;
    const auto last = name.find_last_of("0123456789", stem == 0 ? 0 : stem - 1);
    if (last == std::string::npos || last >= stem) return std::nullopt;
    auto first = last;
    while (first > 0 && name[first - 1] >= '0' && name[first - 1] <= '9') --first;
    return NamePattern{name.substr(0, first), name.substr(last + 1)};
}

std::optional<NamePattern> iterationFormatName(const std::string& format) {
    // "%T", or "%0<width>T" as openPMD-api writes padded names; the width is not enforced.
    const auto pct = format.find('%');
    if (pct == std::string::npos) return std::nullopt;
    auto t = pct + 1;
    while (t < format.size() && format[t] >= '0' && format[t] <= '9') ++t;
    if (t >= format.size() || format[t] != 'T') return std::nullopt;
    return NamePattern{fileName(format.substr(0, pct)), format.substr(t + 1)};
}

std::vector<Member> members(const Input& input, const std::string& first,
                            const std::optional<NamePattern>& pattern) {
    std::vector<Member> out;
    auto numberOf = [&](const std::string& path) {
        return pattern ? pattern->match(fileName(path)) : std::nullopt;
    };
    switch (input.kind) {
        case Input::Kind::File: {
            if (!numberOf(first)) {
                out.push_back({first, std::nullopt});
                break;
            }
            const fs::path dir = fs::path(first).parent_path();
            for (const std::string& name : filesIn(dir.empty() ? fs::path(".") : dir))
                if (auto n = pattern->match(name)) out.push_back({join(dir, name), n});
            break;
        }
        case Input::Kind::Folder:
            for (const std::string& c : input.candidates)
                if (pattern ? numberOf(c).has_value() : h5::hasHdf5Signature(c))
                    out.push_back({c, numberOf(c)});
            break;
        case Input::Kind::Glob:
            for (const std::string& c : input.candidates) out.push_back({c, numberOf(c)});
            break;
    }
    std::stable_sort(out.begin(), out.end(), [](const Member& a, const Member& b) {
        if (a.number.has_value() != b.number.has_value()) return a.number.has_value();
        if (a.number && *a.number != *b.number) return *a.number < *b.number;
        return util::naturalLess(fileName(a.path), fileName(b.path));
    });
    return out;
}

}  // namespace plume::ingest::series
