// SPDX-License-Identifier: MIT
// plume info FILE --query EXPR: the particles of a step that match a query (ingest/Query.h),
// with all their attributes, and with --follow the same ids across the steps of --steps. Rows
// dropped at read for a NaN/Inf position are listed apart ("dropped"), by id.
#include "InfoQuery.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "Commands.h"
#include "StepRange.h"
#include "plume/Error.h"
#include "plume/ingest/Query.h"

namespace plume::cli {

namespace {

using nlohmann::json;

json number(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return v;
}

/// One row (kept or dropped) as JSON: id, index, position, every attribute read.
json rowJson(std::int64_t id, std::size_t index, const double pos[3],
             const std::vector<ingest::AttributeData>& attrs, std::size_t row, bool dropped) {
    json r = {{"id", id},
              {"index", index},
              {"position", {number(pos[0]), number(pos[1]), number(pos[2])}}};
    if (dropped) r["dropped"] = "non-finite position";
    json a = json::object();
    for (const auto& at : attrs) {
        const std::size_t w = std::size_t(at.components);
        if (w == 1) {
            a[at.name] = number(at.values[row]);
        } else {
            json v = json::array();
            for (std::size_t c = 0; c < w; ++c) v.push_back(number(at.values[row * w + c]));
            a[at.name] = std::move(v);
        }
    }
    r["attributes"] = std::move(a);
    return r;
}

json keptRow(const ingest::ParticleStep& s, std::size_t i) {
    const glm::dvec3 p = s.position(i);
    const double pos[3] = {p.x, p.y, p.z};
    return rowJson(s.ids[i], i, pos, s.attributes, i, false);
}

json droppedRow(const ingest::ParticleStep& s, std::size_t d) {
    return rowJson(s.dropped.ids[d], d, &s.dropped.positions[3 * d], s.dropped.attributes, d, true);
}

std::string text(const json& v) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_array()) {
        std::string s = "(";
        for (std::size_t c = 0; c < v.size(); ++c) s += (c ? ", " : "") + text(v[c]);
        return s + ")";
    }
    if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.7g", v.get<double>());
    return buf;
}

std::string rowText(const json& r) {
    std::string line = "id " + text(r["id"]);
    if (r.contains("absent")) return line + "  absent from this step";
    if (r.contains("dropped")) line += "  DROPPED (non-finite position)";
    line += "  pos " + text(r["position"]);
    for (const auto& [k, v] : r["attributes"].items()) line += "  " + k + " " + text(v);
    return line;
}

void printStep(const json& st, std::size_t limit) {
    std::printf("step %zu (t = %s): %zu of %zu particles match", st["index"].get<std::size_t>(),
                text(st["time"]).c_str(), st["matches"].get<std::size_t>(),
                st["count"].get<std::size_t>());
    if (st.contains("droppedMatches"))
        std::printf("; %zu of %zu rows dropped at read (NaN/Inf position) match",
                    st["droppedMatches"].get<std::size_t>(), st["dropped"].get<std::size_t>());
    std::printf("\n");
    std::size_t shown = 0;
    for (const auto& r : st["particles"]) {
        if (shown++ == limit) {
            std::printf("  ... %zu more (--limit N shows more)\n", st["particles"].size() - limit);
            break;
        }
        std::printf("  %s\n", rowText(r).c_str());
    }
}

}  // namespace

std::string matchText(const ingest::ParticleStep& step, std::size_t row, bool dropped) {
    return rowText(dropped ? droppedRow(step, row) : keptRow(step, row));
}

std::vector<std::uint8_t> queryMask(const ingest::Dataset& ds, std::size_t step,
                                    const ingest::Query& query, std::size_t* matches) {
    ingest::ReadRequest request{.ids = true, .allAttributes = query.needsAllAttributes()};
    if (!request.allAttributes) {
        const auto offered = ds.attributes();
        for (const std::string& name :
             query.attributes())  // 'speed' lists candidates: only those present
            for (const auto& a : offered)
                if (a.name == name) request.attributes.push_back(name);
    }
    const ingest::ParticleStep s = ds.readStep(step, request);
    const auto kept = query.evaluate(s);
    if (matches) *matches = kept.size();
    return ingest::highlightMask(s.count(), kept);
}

int runInfoQuery(const std::string& file, const ingest::OpenOptions& options,
                 const InfoQueryArgs& args) {
    const ingest::Query query = parseQueryFlag(args.query);  // bad query: a clear error first
    const ingest::Dataset ds = ingest::Dataset::open(file, options);
    const StepRange range = parseStepRange(args.steps.empty() ? "0" : args.steps, ds.stepCount());
    json out = {{"file", file}, {"query", args.query}, {"follow", args.follow}};
    if (args.follow && ds.identity() != ingest::Identity::Ids)
        out["warning"] = "the file has no particle ids: --follow follows row indices";
    // Every attribute: matches are listed with all of theirs (the query alone needs
    // query.attributes(), which a renderer asks for instead).
    const ingest::ReadRequest request{.ids = true, .allAttributes = true};
    std::vector<std::int64_t> followed;
    json steps = json::array();
    for (std::size_t i = range.first; i <= range.last; ++i) {
        const ingest::ParticleStep s = ds.readStep(i, request);
        if (args.follow && s.duplicateIds > 0)
            throw plume::Error(file + ": step " + std::to_string(i) + ": " +
                               std::to_string(s.duplicateIds) + " of " + std::to_string(s.count()) +
                               " particles repeat an id of that step, so --follow cannot tell "
                               "them apart (ids must be unique per step)");
        json st = {
            {"index", i}, {"time", s.time}, {"count", s.count()}, {"dropped", s.droppedNonFinite}};
        json rows = json::array();
        if (!args.follow || i == range.first) {
            const auto kept = query.evaluate(s);
            const auto dropped = query.evaluateDropped(s);
            st["matches"] = kept.size();
            if (s.droppedNonFinite) st["droppedMatches"] = dropped.size();
            for (const std::size_t d : dropped) rows.push_back(droppedRow(s, d));
            for (const std::size_t k : kept) rows.push_back(keptRow(s, k));
            if (args.follow) {
                for (const std::size_t d : dropped) followed.push_back(s.dropped.ids[d]);
                for (const std::size_t k : kept) followed.push_back(s.ids[k]);
            }
        } else {
            std::unordered_map<std::int64_t, std::size_t> kept, dropped;
            kept.reserve(s.count());
            for (std::size_t k = 0; k < s.count(); ++k) kept.emplace(s.ids[k], k);
            for (std::size_t d = 0; d < s.dropped.count(); ++d)
                dropped.emplace(s.dropped.ids[d], d);
            std::size_t found = 0;
            for (const std::int64_t id : followed) {
                if (const auto it = dropped.find(id); it != dropped.end()) {
                    rows.push_back(droppedRow(s, it->second)), ++found;
                } else if (const auto kt = kept.find(id); kt != kept.end()) {
                    rows.push_back(keptRow(s, kt->second)), ++found;
                } else {
                    rows.push_back({{"id", id}, {"absent", true}});
                }
            }
            st["matches"] = found;
            st["followed"] = followed.size();
        }
        if (s.droppedNonFinite > s.dropped.count())
            st["droppedNotKept"] = s.droppedNonFinite - s.dropped.count();
        st["particles"] = std::move(rows);
        steps.push_back(std::move(st));
    }
    out["steps"] = std::move(steps);
    if (args.json) {
        std::cout << out.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
        return 0;
    }
    std::printf("%s: query '%s'%s\n", file.c_str(), args.query.c_str(),
                args.follow ? " (following the ids of the first step)" : "");
    if (out.contains("warning"))
        std::printf("  warning: %s\n", out["warning"].get<std::string>().c_str());
    for (const auto& st : out["steps"]) {
        printStep(st, args.limit);
        if (st.contains("droppedNotKept"))
            std::printf("  (%zu more dropped rows are counted but not kept for queries)\n",
                        st["droppedNotKept"].get<std::size_t>());
    }
    return 0;
}

}  // namespace plume::cli
