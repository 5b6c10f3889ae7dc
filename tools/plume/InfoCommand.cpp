// SPDX-License-Identifier: MIT
// plume info: what is in a particle file, as a table or as JSON (keys in docs/CLI.md).
#include <algorithm>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "BakeFlags.h"
#include "Commands.h"
#include "InfoQuery.h"
#include "plume/ingest/Error.h"

namespace plume::cli {

namespace {

using nlohmann::json;

json boundsJson(const ingest::Bounds& b) {
    if (b.empty()) return nullptr;
    return {{"lo", {b.lo.x, b.lo.y, b.lo.z}}, {"hi", {b.hi.x, b.hi.y, b.hi.z}}};
}

// The box holding most of the particles (ingest/Extent.h) and the outliers beyond it.
json extentJson(const ingest::Extent& e) {
    json j = boundsJson(e.box);
    if (j.is_null()) return j;
    j["outliers"] = e.outliers;
    j["outlierIds"] = e.outlierIds;
    return j;
}

// Everything `plume info` knows about one file; the table is printed from this too.
json describe(const std::string& file, const ingest::OpenOptions& options, bool allBounds) {
    json out = {{"file", file}};
    std::vector<std::string> errors;
    const ingest::Dataset ds = ingest::Dataset::open(file, options);
    out["layout"] = ds.layout();
    out["steps"] = ds.stepCount();
    out["identity"] = ds.identity() == ingest::Identity::Ids ? "ids" : "index";
    out["seedVolume"] = ds.seedVolume() ? json(*ds.seedVolume()) : json(nullptr);
    json steps = json::array();
    std::size_t minCount = SIZE_MAX, maxCount = 0;
    for (std::size_t i = 0; i < ds.stepCount(); ++i) {
        const ingest::StepInfo& s = ds.step(i);
        json j = {{"index", i},       {"time", s.time},         {"timeFromFile", s.timeFromFile},
                  {"count", s.count}, {"location", s.location}, {"attributes", s.attributeNames}};
        if (s.problem) {
            j["problem"] = *s.problem;
            errors.push_back("step " + std::to_string(i) + " (" + s.location + "): " + *s.problem);
        } else {
            minCount = std::min(minCount, s.count);
            maxCount = std::max(maxCount, s.count);
        }
        steps.push_back(std::move(j));
    }
    out["stepList"] = std::move(steps);
    out["particles"] = {{"min", minCount == SIZE_MAX ? 0 : minCount}, {"max", maxCount}};
    json attrs = json::array();
    for (const ingest::AttributeInfo& a : ds.attributes())
        attrs.push_back({{"name", a.name},
                         {"components", a.components},
                         {"type", ingest::scalarTypeName(a.type)},
                         {"sources", a.sources}});
    out["attributes"] = std::move(attrs);
    json props = json::object();
    for (const auto& [k, v] : ds.properties()) props[k] = v;
    out["properties"] = std::move(props);
    std::vector<std::string> warnings = ds.warnings();
    json bounds = json::object();
    try {
        if (ds.stepCount() > 0 && !ds.step(0).problem) {
            const ingest::ParticleStep first = ds.readStep(0);  // ids name the outliers
            bounds["first"] = boundsJson(first.bounds);
            const ingest::Extent extent = ingest::robustExtent(first);
            bounds["extent"] = extentJson(extent);
            warnings.insert(warnings.end(), first.warnings.begin(), first.warnings.end());
            if (extent.outliers)
                warnings.push_back("step 0: " +
                                   extent.warning("the bake's radius rule and grid frame"));
        }
    } catch (const ingest::IngestError& e) {
        errors.push_back(e.what());
    }
    if (allBounds) {
        std::vector<std::string> failed;
        bounds["all"] = boundsJson(ds.allStepsBounds(&failed));
        errors.insert(errors.end(), failed.begin(), failed.end());
    }
    out["bounds"] = std::move(bounds);
    out["warnings"] = warnings;
    out["errors"] = errors;
    return out;
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string boundsText(const json& b) {
    if (b.is_null()) return "(empty)";
    std::string s;
    for (int c = 0; c < 3; ++c)
        s += std::string(c ? " x " : "") + "[" + fmt(b["lo"][c].get<double>()) + ", " +
             fmt(b["hi"][c].get<double>()) + "]";
    return s;
}

std::string extentText(const json& e) {
    if (e.is_null()) return "(empty)";
    const std::size_t n = e["outliers"];
    return boundsText(e) +
           (n == 0 ? " (holds every particle)"
                   : " (" + std::to_string(n) + (n == 1 ? " outlier" : " outliers") + " beyond)");
}

void printTable(const json& d, std::size_t maxSteps) {
    auto row = [](const char* key, const std::string& value) {
        std::printf("  %-12s %s\n", key, value.c_str());
    };
    std::printf("%s\n", d["file"].get<std::string>().c_str());
    row("layout", d["layout"]);
    const auto& steps = d["stepList"];
    std::string stepText = std::to_string(steps.size());
    if (!steps.empty())
        stepText += ", t = " + fmt(steps.front()["time"]) + " .. " + fmt(steps.back()["time"]);
    row("steps", stepText);
    const std::size_t lo = d["particles"]["min"], hi = d["particles"]["max"];
    row("particles", lo == hi ? std::to_string(lo) + " per step"
                              : std::to_string(lo) + " .. " + std::to_string(hi) + " per step");
    row("identity", d["identity"] == "ids" ? "particle ids" : "row index (no ids)");
    if (d["bounds"].contains("first"))
        row("bounds", boundsText(d["bounds"]["first"]) + " (step 0)");
    if (d["bounds"].contains("extent")) row("extent", extentText(d["bounds"]["extent"]));
    if (d["bounds"].contains("all")) row("bounds all", boundsText(d["bounds"]["all"]));
    if (!d["seedVolume"].is_null()) row("seed volume", fmt(d["seedVolume"]));
    std::printf("  attributes\n");
    if (d["attributes"].empty()) std::printf("    (none)\n");
    for (const auto& a : d["attributes"]) {
        std::string src;
        for (const auto& s : a["sources"]) src += (src.empty() ? "" : ",") + s.get<std::string>();
        std::printf("    %-20s %d x %-8s %s\n", a["name"].get<std::string>().c_str(),
                    a["components"].get<int>(), a["type"].get<std::string>().c_str(),
                    a["sources"].size() > 1 ? ("(" + src + ")").c_str() : "");
    }
    if (!d["properties"].empty()) {
        std::printf("  properties\n");
        for (const auto& [k, v] : d["properties"].items()) {
            std::string text = v.get<std::string>();
            if (text.size() > 100) text = text.substr(0, 97) + "...";
            std::printf("    %-20s %s\n", k.c_str(), text.c_str());
        }
    }
    std::printf("  %-6s %-14s %-10s %s\n", "step", "time", "particles", "location");
    for (std::size_t i = 0; i < steps.size(); ++i) {
        if (steps.size() > maxSteps && i == maxSteps - 3) {
            std::printf("  ... %zu more steps (--all-steps lists them)\n", steps.size() - maxSteps);
            i = steps.size() - 3;
        }
        const auto& s = steps[i];
        std::printf(
            "  %-6zu %-14s %-10zu %s%s\n", i, fmt(s["time"]).c_str(), s["count"].get<std::size_t>(),
            s["location"].get<std::string>().c_str(),
            s.contains("problem") ? ("  ERROR: " + s["problem"].get<std::string>()).c_str() : "");
    }
    for (const auto& w : d["warnings"])
        std::printf("  warning: %s\n", w.get<std::string>().c_str());
    for (const auto& e : d["errors"]) std::printf("  error: %s\n", e.get<std::string>().c_str());
}

}  // namespace

void addInfoCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::vector<std::string> files;
        std::string demo, cache;
        bool json = false, allBounds = false, allSteps = false;
        DatasetFlags flags;
        InfoQueryArgs query;
        std::string step;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "info", "Show layout, steps, times, counts, bounds, attributes and warnings of files");
    cmd->add_option("FILE", args->files, "HDF5 particle files");
    cmd->add_option(
        "--demo", args->demo,
        "Describe a built-in demo (karman, jet, dambreak) instead of files (written on first use)");
    cmd->add_option("--cache", args->cache,
                    "Cache folder holding the demo files (default: $XDG_CACHE_HOME/plume)");
    cmd->add_flag("--json", args->json, "Print one JSON document (an array, one object per file)");
    cmd->add_flag("--all-bounds", args->allBounds,
                  "Also compute bounds over all steps (reads every step)");
    cmd->add_flag("--all-steps", args->allSteps, "List every step, not the first and last few");
    cmd->add_option("--query", args->query.query,
                    "List the particles matching EXPR with all their attributes (docs/CLI.md: "
                    "'speed > 5', 'nonfinite', 'top 10 by density', 'id == 42 or nan(x)')");
    auto* stepOpt =
        cmd->add_option("--step", args->step, "With --query: the step to search (default 0)");
    cmd->add_option("--steps", args->query.steps,
                    "With --query: steps a:b (with --follow: follow across them)")
        ->excludes(stepOpt);
    cmd->add_flag(
        "--follow", args->query.follow,
        "With --query: the ids matching in the first step of --steps, in every step of it");
    cmd->add_option("--limit", args->query.limit,
                    "With --query: rows printed per step (default 20)");
    args->flags.add(*cmd);
    cmd->callback([args, &exitCode] {
        if (args->files.empty() ||
            !args->demo.empty()) {  // FILE... or --demo NAME, as every command
            if (!args->files.empty())
                throw plume::UsageError("give FILE... or --demo NAME (not both)");
            BakeFlags where;
            where.cache = args->cache;
            args->files = {where.inputPath("", args->demo, stderr)};
        } else if (!args->cache.empty()) {
            throw plume::UsageError("--cache goes with --demo (plume info reads no cache)");
        }
        const ingest::OpenOptions options = args->flags.options();
        if (!args->query.query.empty()) {
            InfoQueryArgs q = args->query;
            q.json = args->json;
            if (!args->step.empty()) q.steps = args->step;
            for (const std::string& file : args->files)
                exitCode = std::max(exitCode, runInfoQuery(file, options, q));
            return;
        }
        if (args->query.follow || !args->query.steps.empty() || !args->step.empty())
            throw plume::UsageError("--step, --steps and --follow go with --query");
        json all = json::array();
        for (const std::string& file : args->files) {
            json d;
            try {
                d = describe(file, options, args->allBounds);
            } catch (const ingest::IngestError& e) {
                d = {{"file", file}, {"errors", {e.what()}}};
            }
            if (!d["errors"].empty()) exitCode = 1;
            if (!args->json) {
                if (d.contains("layout"))
                    printTable(d, args->allSteps ? SIZE_MAX : 12);
                else
                    std::fprintf(stderr, "plume: error: %s\n",
                                 d["errors"][0].get<std::string>().c_str());
            }
            all.push_back(std::move(d));
        }
        // The readers escape file strings; user paths may still hold bytes that are not UTF-8.
        if (args->json)
            std::cout << all.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
    });
}

}  // namespace plume::cli
