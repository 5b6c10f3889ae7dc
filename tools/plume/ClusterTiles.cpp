// SPDX-License-Identifier: MIT
#include "ClusterTiles.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

#include "plume/Error.h"

namespace plume::cli {

namespace {

using nlohmann::json;

constexpr std::string_view kCutPrefix = "cut ";  // a round-1 result that is a cut, not a report

json cutToJson(const cache::TileCut& c) {
    json tiles = json::array();
    for (const auto& t : c.tiles) tiles.push_back({t.first, t.last, t.particles, t.bytes});
    return {{"cut", c.step.index},
            {"axis", c.axis},
            {"base", c.base},
            {"tiles", tiles},
            {"unplaceable", c.unplaceable},
            {"time", c.step.time},
            {"count", c.step.count},
            {"dropped", c.step.droppedNonFinite},
            {"warnings", c.step.warnings},
            {"tileBytes", c.stats.tileBytes},
            {"read", c.stats.readSeconds}};
}

cache::TileCut cutFromJson(const json& j) {
    cache::TileCut c;
    c.step.index = j.at("cut");
    c.axis = c.stats.axis = j.at("axis");
    c.base = j.at("base");
    for (const auto& t : j.at("tiles"))
        c.tiles.push_back({t.at(0).get<std::size_t>(), t.at(1).get<std::size_t>(),
                           t.at(2).get<std::size_t>(), t.at(3).get<double>()});
    c.unplaceable = j.at("unplaceable");
    c.step.time = j.at("time");
    c.step.count = j.at("count");
    c.step.droppedNonFinite = j.at("dropped");
    c.step.warnings = j.at("warnings").get<std::vector<std::string>>();
    c.stats.tileBytes = j.at("tileBytes");
    c.stats.readSeconds = j.at("read");
    c.stats.passes = 1;
    return c;
}

/// What the ranks that baked a step's tiles say of them, gathered on rank 0 and sent to all.
struct TileSummary {
    cache::TiledBakeStats stats;  // over every tile: passes, times, the largest, the ranks
    std::string used, device, error;
    std::set<int> ranks;
    std::size_t done = 0;
};

json summaryToJson(const TileSummary& s) {
    return {{"tiles", s.stats.tiles},
            {"passes", s.stats.passes},
            {"largest", s.stats.largestTile},
            {"peak", s.stats.estimatedPeakBytes},
            {"read", s.stats.readSeconds},
            {"bake", s.stats.bakeSeconds},
            {"ranks", s.ranks.size()},
            {"used", s.used},
            {"device", s.device},
            {"error", s.error}};
}

/// Every cut step and where its tiles are in the flat list of round 2.
struct Cuts {
    std::vector<cache::TileCut> steps;
    std::vector<std::pair<std::size_t, std::size_t>> tiles;  // (index into steps, tile)
};

Cuts parseCuts(const std::string& text) {
    Cuts c;
    for (const json& j : json::parse(text)) c.steps.push_back(cutFromJson(j));
    // The largest tiles first: the last handed out are the short ones.
    for (std::size_t s = 0; s < c.steps.size(); ++s)
        for (std::size_t k = 0; k < c.steps[s].tiles.size(); ++k) c.tiles.emplace_back(s, k);
    std::stable_sort(c.tiles.begin(), c.tiles.end(), [&](const auto& a, const auto& b) {
        return c.steps[a.first].tiles[a.second].particles >
               c.steps[b.first].tiles[b.second].particles;
    });
    return c;
}

/// Test hook (tests/cli/mpi_bake_cli_test.cpp): PLUME_TEST_KILL_TILE=T makes the rank handed
/// tile T of round 2 (in handing-out order) die by SIGKILL before baking it.
void maybeDie(std::size_t tile) {
    static const char* hook = std::getenv("PLUME_TEST_KILL_TILE");
    if (hook && *hook && std::strtoull(hook, nullptr, 10) == tile) std::raise(SIGKILL);
}

std::string tileError(std::exception_ptr e) {
    try {
        std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
        return "out of memory (--memory bounds a rank's tile)";
    } catch (const std::exception& x) {
        return x.what();
    }
}

}  // namespace

bool isCut(const std::string& text) {
    return text.starts_with(kCutPrefix);  // a StepReport's JSON starts with '{'
}

std::string bakeOrCut(cache::Workspace& ws, cache::StepBaker& baker, std::size_t i) {
    std::string cut;
    const StepReport r = reportStep(i, true, [&]() -> std::optional<cache::StepOutcome> {
        cache::StepInput in;
        if (auto hit = baker.load(i, in)) return hit;
        if (!baker.streams(i, in)) {
            baker.read(i, in);
            return baker.bake(in);
        }
        const cache::TileCut c = baker.cut(i);
        if (c.tiles.size() < 2)  // one slab holds it: bake it here, as bakeBounded would
            return baker.finish(i, in, c, [&](std::size_t k, double, cache::TiledBakeStats& st) {
                return baker.bakeTile(i, c, k, st);
            });
        ws.disk().removeTiles(ws.dataset().source(), baker.params(), i);  // a killed job's
        cut = std::string(kCutPrefix) + cutToJson(c).dump();
        return std::nullopt;
    });
    return cut.empty() ? r.toJson() : cut;
}

std::vector<double> spreadTiles(MpiJob& job, cache::Workspace& ws, cache::StepBaker& baker,
                                const std::vector<std::string>& cutTexts, BakeTally& tally) {
    json all = json::array();
    for (const std::string& t : cutTexts)
        all.push_back(json::parse(std::string_view(t).substr(kCutPrefix.size())));
    const Cuts cuts = parseCuts(job.broadcast(all.dump()));
    std::vector<double> busy(std::size_t(job.size()), 0.0);
    if (cuts.steps.empty()) return busy;
    const ingest::SourceIdentity source = ws.dataset().source();
    const cache::DensityParams params = baker.params();
    const bool root = job.rank() == 0;

    // Round 2: every tile, on whichever rank is free, into the cache's tiles/.
    std::vector<std::size_t> items(cuts.tiles.size());
    for (std::size_t t = 0; t < items.size(); ++t) items[t] = t;
    std::vector<TileSummary> summary(cuts.steps.size());
    auto add = [](std::vector<double>& sum, const std::vector<double>& b) {
        for (std::size_t r = 0; r < b.size() && r < sum.size(); ++r) sum[r] += b[r];
    };
    add(busy,
        job.distribute(
            items,
            [&](std::size_t t) {
                maybeDie(t);
                const auto [s, k] = cuts.tiles[t];
                const cache::TileCut& c = cuts.steps[s];
                json r = {{"s", s}, {"k", k}, {"error", ""}};
                try {
                    cache::TiledBakeStats st;
                    const kernels::BakeOutcome b = baker.bakeTile(c.step.index, c, k, st);
                    ws.disk().storeTile(source, params, c.step.index, k, c.tiles.size(), b.blocks);
                    r.update({{"read", st.readSeconds},
                              {"bake", st.bakeSeconds},
                              {"largest", st.largestTile},
                              {"peak", st.estimatedPeakBytes},
                              {"used", kernels::backendName(b.used)},
                              {"device", b.device}});
                } catch (...) {
                    r["error"] = "tile " + std::to_string(k + 1) + " of " +
                                 std::to_string(c.tiles.size()) + ": " +
                                 tileError(std::current_exception());
                }
                return r.dump();
            },
            [&](int from, const std::string& text) {
                const json r = json::parse(text);
                TileSummary& m = summary[r.at("s").get<std::size_t>()];
                m.ranks.insert(from);
                ++m.done;
                if (const std::string e = r.at("error"); !e.empty()) {
                    if (m.error.empty()) m.error = "rank " + std::to_string(from) + ": " + e;
                    return;
                }
                cache::TiledBakeStats& st = m.stats;
                ++st.tiles;
                ++st.passes;
                st.readSeconds += r.at("read").get<double>();
                st.bakeSeconds += r.at("bake").get<double>();
                st.largestTile = std::max(st.largestTile, r.at("largest").get<std::size_t>());
                st.estimatedPeakBytes = std::max(st.estimatedPeakBytes, r.at("peak").get<double>());
                m.used = r.at("used"), m.device = r.at("device");
            }));

    // Round 3: each step whose tiles are all in, merged by one rank.
    json sums = json::array();
    for (const TileSummary& m : summary) sums.push_back(summaryToJson(m));
    const json got = json::parse(job.broadcast(root ? sums.dump() : std::string()));
    std::vector<std::size_t> merges;
    for (std::size_t s = 0; s < cuts.steps.size(); ++s) {
        const std::string error = got.at(s).at("error");
        if (error.empty()) {
            merges.push_back(s);
        } else if (root) {
            StepReport r;
            r.step = cuts.steps[s].step.index;
            r.failed = true;
            r.error = error;
            tally.add(r, -1);
            ws.disk().removeTiles(source, params, r.step);
        }
    }
    add(busy, job.distribute(
                  merges,
                  [&](std::size_t s) {
                      const cache::TileCut& c = cuts.steps[s];
                      const json& m = got.at(s);
                      const std::size_t i = c.step.index;
                      const StepReport r = reportStep(i, true, [&] {
                          cache::StepInput in;
                          std::optional<cache::StepOutcome> o = baker.finish(
                              i, in, c, [&](std::size_t k, double, cache::TiledBakeStats& st) {
                                  if (k == 0) {  // what the tiles' ranks measured
                                      st.tiles = m.at("tiles");
                                      st.passes += m.at("passes").get<std::size_t>();
                                      st.readSeconds += m.at("read").get<double>();
                                      st.bakeSeconds = m.at("bake");
                                      st.largestTile = m.at("largest");
                                      st.estimatedPeakBytes = m.at("peak");
                                      st.ranks = m.at("ranks");
                                  }
                                  kernels::BakeOutcome b;
                                  b.blocks =
                                      ws.disk().loadTile(source, params, i, k, c.tiles.size());
                                  b.used = kernels::parseBackend(m.at("used").get<std::string>());
                                  b.device = m.at("device");
                                  return b;
                              });
                          ws.disk().removeTiles(source, params, i);
                          return o;
                      });
                      return r.toJson();
                  },
                  [&](int from, const std::string& text) { tally.addJson(text, from); }));
    return busy;
}

}  // namespace plume::cli
