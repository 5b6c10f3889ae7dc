// SPDX-License-Identifier: MIT
// The readers' one-pass paths (issue 15: rows to origin + offsets in cache-sized chunks,
// interleaved rows without a split, openPMD's scale-add fused) against what the readers
// returned before them. Every step of every file in tests/data/real and /sim is read with
// ids and all attributes and hashed (origin, offsets, ids, attributes, bounds and counts, bit
// for bit); the table holds the hashes the previous readers (ffb0f7f) gave. These files have
// at most 2^16 rows per step, so the origin rule's sample (the first chunk) is the same.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <string>

#include "plume/ingest/Dataset.h"

using namespace plume::ingest;

namespace {

struct Fnv {
    std::uint64_t h = 1469598103934665603ull;
    void add(const void* p, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    }
    template <class T>
    void add(const std::vector<T>& v) {
        add(v.data(), v.size() * sizeof(T));
    }
    void add(double v) { add(&v, sizeof v); }
};

std::uint64_t hashStep(const ParticleStep& s) {
    Fnv f;
    f.add(double(s.count()));
    f.add(s.origin.x), f.add(s.origin.y), f.add(s.origin.z);
    f.add(s.offsets);
    f.add(s.ids);
    f.add(double(s.idsFromFile)), f.add(double(s.duplicateIds)), f.add(double(s.nonFiniteIds));
    for (const AttributeData& a : s.attributes) {
        f.add(a.name.data(), a.name.size());
        f.add(double(a.components));
        f.add(a.values);
    }
    f.add(s.bounds.lo.x), f.add(s.bounds.lo.y), f.add(s.bounds.lo.z);
    f.add(s.bounds.hi.x), f.add(s.bounds.hi.y), f.add(s.bounds.hi.z);
    f.add(double(s.droppedNonFinite));
    return f.h;
}

// file (relative to tests/data) -> hash of each step, from the readers at ffb0f7f (built from
// ffb0f7f's ingest and run over the cut-down test data; the droplets' four frames match the
// full file's first four).
const std::map<std::string, std::vector<std::uint64_t>>& golden() {
    static const std::map<std::string, std::vector<std::uint64_t>> g = {
#include "read_identity_golden.inc"
    };
    return g;
}

}  // namespace

TEST(ReadIdentity, EveryRealFileStepMatchesThePreviousReaders) {
    std::size_t files = 0, steps = 0;
    std::string table;  // printed on failure: the lines of read_identity_golden.inc
    for (const char* folder : {"real", "sim"}) {
        std::vector<std::filesystem::path> paths;
        for (const auto& e :
             std::filesystem::directory_iterator(std::string(PLUME_TEST_DATA) + "/" + folder))
            if (e.path().extension() != ".txt" && e.path().extension() != ".md")
                paths.push_back(e.path());
        std::sort(paths.begin(), paths.end());
        for (const auto& p : paths) {
            const std::string rel = std::string(folder) + "/" + p.filename().string();
            std::optional<Dataset> ds;
            try {
                ds.emplace(Dataset::open(p.string()));
            } catch (const std::exception&) {
                continue;  // a file the readers refuse is the other tests' business
            }
            std::vector<std::uint64_t> hashes;
            ParticleStep s;
            for (std::size_t i = 0; i < ds->stepCount(); ++i) {
                if (ds->step(i).problem) {
                    hashes.push_back(0);
                    continue;
                }
                ds->readStep(i, {.ids = true, .allAttributes = true}, s);
                hashes.push_back(hashStep(s));
            }
            table += "    {\"" + rel + "\", {";
            for (std::size_t i = 0; i < hashes.size(); ++i)
                table += (i ? ", " : "") + std::to_string(hashes[i]) + "ull";
            table += "}},\n";
            ++files, steps += hashes.size();
            const auto it = golden().find(rel);
            if (it == golden().end()) {
                ADD_FAILURE() << rel << ": no golden hashes";
                continue;
            }
            EXPECT_EQ(hashes, it->second) << rel << ": a step reads differently than before";
        }
    }
    EXPECT_EQ(files, golden().size());
    EXPECT_GT(steps, 20u);
    if (HasFailure()) std::printf("read_identity_golden.inc as read now:\n%s", table.c_str());
}
