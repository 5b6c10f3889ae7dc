// SPDX-License-Identifier: MIT
// What the readers check on input that used to crash, block or read wrong data without a
// word (issue 13): strings that are not UTF-8, ids as stored (uint64, NaN, repeated), NaN
// times, H5MD box edges, openPMD unitSI and time, files with several layouts' markers,
// [N][1] datasets, FIFOs and steps that all fail. Each case is a file written here.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "H5.h"
#include "TestFiles.h"
#include "Util.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::TempDir;

namespace {

std::string joined(const std::vector<std::string>& lines) {
    std::string all;
    for (const std::string& l : lines) all += l + "\n";
    return all;
}

// Fails the test unless exactly one line of `lines` holds every part.
void expectLine(const std::vector<std::string>& lines, const std::vector<std::string>& parts) {
    std::size_t hits = 0;
    for (const std::string& l : lines) {
        bool all = true;
        for (const std::string& p : parts) all = all && l.find(p) != std::string::npos;
        hits += all;
    }
    EXPECT_EQ(hits, 1u) << "no single line has all of the parts; lines:\n" << joined(lines);
}

std::string openError(const std::string& path, OpenOptions options = {}) {
    try {
        (void)Dataset::open(path, options);
    } catch (const IngestError& e) {
        return e.what();
    }
    return "";
}

// x = 0..n-1, y = 1, z = 2 at one step.
void step(H5Builder& b, const std::string& group, std::size_t n, double time) {
    std::vector<double> xyz;
    for (std::size_t i = 0; i < n; ++i) xyz.insert(xyz.end(), {double(i), 1.0, 2.0});
    plume::test::addH5PartStep(b, group, xyz, time);
}

}  // namespace

// --- selections of the dataset's own rank ------------------------------------------------

TEST(ReaderChecks, ColumnDatasetsOfShapeNx1AreReadAsTheirValues) {
    TempDir dir;
    const std::string path = dir.file("columns.h5part");
    {
        H5Builder b(path);
        b.group("/Step#0");
        b.doubles("/Step#0/x", {1, 2, 3}, {3, 1});
        b.floats("/Step#0/y", {4, 5, 6}, {3, 1});
        b.doubles("/Step#0/z", {7, 8, 9});
        b.floats("/Step#0/mass", {0.5f, 0.25f, 0.125f}, {3, 1});
    }
    const Dataset ds = Dataset::open(path);
    const ParticleStep s = ds.readStep(0, {.allAttributes = true});
    ASSERT_EQ(s.count(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_DOUBLE_EQ(s.position(i).x, double(i + 1));
        EXPECT_DOUBLE_EQ(s.position(i).y, double(i + 4));
        EXPECT_DOUBLE_EQ(s.position(i).z, double(i + 7));
    }
    ASSERT_NE(s.attribute("mass"), nullptr);
    EXPECT_EQ(s.attribute("mass")->values, (std::vector<float>{0.5f, 0.25f, 0.125f}));
}

TEST(ReaderChecks, ASelectionOfAnotherRankIsRefusedNamingTheShape) {
    TempDir dir;
    const std::string path = dir.file("wide.h5");
    {
        H5Builder b(path);
        b.doubles("/wide", {1, 2, 3, 4, 5, 6, 7, 8}, {4, 2});
    }
    const h5::Handle file = h5::openFile(path);
    const h5::Where where{path, 3};
    const h5::Handle ds = h5::openDataset(file.get(), "/wide", where);
    std::vector<double> out(8);
    try {
        h5::readDoubles(ds.get(), {0}, {4}, out.data(), "/wide", where);
        FAIL() << "a 1-D selection on a [4][2] dataset was read";
    } catch (const IngestError& e) {
        EXPECT_EQ(std::string(e.what()), path +
                                             ": /wide (step 3): has shape [4][2] (rank 2), "
                                             "where rank 1 was expected");
    }
    h5::readDoubles(ds.get(), {1, 0}, {2, 2}, out.data(), "/wide", where);
    EXPECT_EQ(out[0], 3.0);
    EXPECT_EQ(out[3], 6.0);
}
