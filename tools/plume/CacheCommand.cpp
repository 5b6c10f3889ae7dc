// SPDX-License-Identifier: MIT
// plume cache: what the disk cache holds (--list) and removing what is no longer wanted
// (--prune): sources whose files changed or are gone, unused ones, one source, or down to a size.
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "Commands.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/cache/DiskCache.h"

namespace plume::cli {

namespace {

/// "30d", "12h", "45m", "90s" (a bare number is days).
std::chrono::seconds parseAge(const std::string& text) {
    std::size_t used = 0;
    double v = -1;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    const std::string unit = text.substr(used);
    double scale = 0;
    if (unit.empty() || unit == "d")
        scale = 86400;
    else if (unit == "h")
        scale = 3600;
    else if (unit == "m")
        scale = 60;
    else if (unit == "s")
        scale = 1;
    if (used == 0 || !(v >= 0) || scale == 0 || v * scale > 1e12)
        throw plume::UsageError("--older-than '" + text +
                                "': expected an age such as 30d, 12h, 45m or 90s");
    return std::chrono::seconds(std::int64_t(v * scale));
}

std::string when(std::chrono::system_clock::time_point t) {
    if (t == std::chrono::system_clock::time_point{}) return "never";
    const std::time_t tt = std::chrono::system_clock::to_time_t(t);
    std::tm tm{};
    ::localtime_r(&tt, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M", &tm);
    return buf;
}

std::string productsText(const cache::CacheSourceSummary& s) {
    std::string out;
    for (const auto& [name, n] : s.products)
        out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + name;
    return out.empty() ? "no entries" : out;
}

}  // namespace

void addCacheCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::string cache, olderThan, maxSize, source;
        bool list = false, prune = false, orphaned = false, dryRun = false, json = false;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "cache", "List the disk cache (--list) or remove entries from it (--prune)");
    cmd->add_option("--cache", args->cache, "Cache folder (default: $XDG_CACHE_HOME/plume)");
    cmd->add_flag("--list", args->list,
                  "Every source in the cache: its steps, products, bytes and last use");
    cmd->add_flag("--json", args->json, "With --list: as JSON");
    cmd->add_flag(
        "--prune", args->prune,
        "Remove sources whose files changed or are gone (and anything the options below select), "
        "and temporaries left by killed writers");
    cmd->add_option("--older-than", args->olderThan,
                    "With --prune: also sources unused for longer (30d, 12h, ...)");
    cmd->add_option("--max-size", args->maxSize,
                    "With --prune: also the least recently used sources, down to this size");
    cmd->add_option("--source", args->source,
                    "With --prune: every entry of this particle file (or series)");
    cmd->add_flag("--dry-run", args->dryRun, "With --prune: say what would go, remove nothing");
    cmd->callback([args, &exitCode] {
        if (args->list == args->prune)
            throw plume::UsageError("plume cache: give exactly one of --list and --prune");
        if (!args->prune && (!args->olderThan.empty() || !args->maxSize.empty() ||
                             !args->source.empty() || args->dryRun))
            throw plume::UsageError(
                "--older-than, --max-size, --source and --dry-run belong to --prune");
        cache::DiskCache disk(args->cache.empty() ? cache::DiskCache::defaultRoot()
                                                  : std::filesystem::path(args->cache));
        if (args->list) {
            const auto sources = disk.list();
            if (args->json) {
                nlohmann::json j = nlohmann::json::array();
                for (const auto& s : sources)
                    j.push_back({{"folder", s.folder.string()},
                                 {"path", s.path},
                                 {"paths", s.paths},
                                 {"layout", s.layout},
                                 {"orphaned", s.orphaned},
                                 {"orphanReason", s.orphanReason},
                                 {"parameterSets", s.parameterSets},
                                 {"steps", s.steps},
                                 {"products", s.products},
                                 {"bytes", s.bytes},
                                 {"lastUsed", when(s.lastUsed)}});
                std::printf(
                    "%s\n",
                    j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
            } else {
                std::uintmax_t total = 0;
                std::printf("plume cache: %s, %zu sources\n", disk.root().string().c_str(),
                            sources.size());
                for (const auto& s : sources) {
                    total += s.bytes;
                    std::printf("  %s\n", s.path.c_str());
                    for (std::size_t p = 1; p < s.paths.size(); ++p)
                        std::printf("    also used at %s\n", s.paths[p].c_str());
                    std::printf("    %zu steps (%s) in %zu parameter sets, %s, last used %s%s%s\n",
                                s.steps, productsText(s).c_str(), s.parameterSets,
                                plume::formatBytes(double(s.bytes)).c_str(),
                                when(s.lastUsed).c_str(), s.orphaned ? "; orphaned: " : "",
                                s.orphanReason.c_str());
                }
                std::printf("total %s\n", plume::formatBytes(double(total)).c_str());
            }
            exitCode = 0;
            return;
        }
        cache::CachePruneOptions o;
        o.orphaned = true;
        o.dryRun = args->dryRun;
        if (!args->olderThan.empty()) o.olderThan = parseAge(args->olderThan);
        if (!args->maxSize.empty()) o.maxBytes = byteSizeFlag("--max-size", args->maxSize);
        if (!args->source.empty()) o.source = args->source;
        const cache::CachePruneReport r = disk.prune(o);
        for (const auto& s : r.removed)
            std::printf("  %s %s (%s)%s%s\n", args->dryRun ? "would remove" : "removed",
                        s.path.c_str(), plume::formatBytes(double(s.bytes)).c_str(),
                        s.orphaned ? ": " : "", s.orphanReason.c_str());
        std::printf(
            "plume cache: %s %zu sources, %s; %zu stale temporaries, %zu files of older versions "
            "removed\n",
            args->dryRun ? "would remove" : "removed", r.removed.size(),
            plume::formatBytes(double(r.bytesFreed)).c_str(), r.temporaries, r.legacy);
        exitCode = 0;
    });
}

}  // namespace plume::cli
