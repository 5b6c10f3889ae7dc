// SPDX-License-Identifier: MIT
// Malformed input: every case is an IngestError naming the file, the object and what is
// wrong; nothing crashes, nothing is written.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "TestFiles.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"
#include "plume/ingest/H5PartWriter.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::TempDir;

namespace {

// Opens and reads everything; returns the first error message, or "" when all was fine.
std::string openAndReadAll(const std::string& path, OpenOptions options = {}) {
    try {
        const Dataset ds = Dataset::open(path, options);
        for (std::size_t i = 0; i < ds.stepCount(); ++i) ds.readStep(i, {.allAttributes = true});
        return "";
    } catch (const IngestError& e) {
        return e.what();
    }
}

void expectError(const std::string& path, const std::vector<std::string>& parts,
                 OpenOptions options = {}) {
    const std::string msg = openAndReadAll(path, options);
    ASSERT_FALSE(msg.empty()) << path << " was accepted";
    EXPECT_NE(msg.find(path), std::string::npos) << "names the file: " << msg;
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
}

void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

std::string goodFile(const TempDir& dir, const std::string& name) {
    const std::string path = dir.file(name);
    H5PartWriter w(path);
    std::vector<float> xyz(300);
    for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = float(i);
    std::vector<std::int64_t> ids(100);
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::int64_t(i);
    const std::vector<float> speed(100, 1.0f);
    const H5PartWriter::Field f[] = {{"speed", 1, speed}};
    for (std::size_t s = 0; s < 3; ++s)
        w.writeStep(s, double(s), std::span<const float>(xyz), ids, f);
    w.commit();
    return path;
}

}  // namespace

TEST(BadInput, MissingEmptyFolderAndNotHdf5) {
    TempDir dir;
    expectError(dir.file("nope.h5part"), {"no such file"});
    writeText(dir.file("empty.h5"), "");
    expectError(dir.file("empty.h5"), {"empty file"});
    writeText(dir.file("text.h5"), "x,y,z\n1,2,3\n");
    expectError(dir.file("text.h5"), {"not an HDF5 file"});
    expectError(dir.path().string(), {"is a folder"});
}

TEST(BadInput, TruncatedFiles) {
    TempDir dir;
    const std::string good = goodFile(dir, "good.h5part");
    const auto bytes = plume::test::fileBytes(good);
    for (std::size_t keep :
         {std::size_t(8), std::size_t(100), bytes.size() / 2, bytes.size() - 10}) {
        const std::string path = dir.file("cut" + std::to_string(keep) + ".h5part");
        std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(keep));
        const std::string msg = openAndReadAll(path);
        EXPECT_FALSE(msg.empty()) << "truncated to " << keep << " bytes was accepted";
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
    }
}

TEST(BadInput, FlippedBytesNeverCrash) {
    TempDir dir;
    const std::string good = goodFile(dir, "good.h5part");
    const auto bytes = plume::test::fileBytes(good);
    std::mt19937 rng(12345);
    int refused = 0;
    for (int trial = 0; trial < 150; ++trial) {
        auto damaged = bytes;
        // Mostly the metadata near the front, sometimes anywhere.
        const std::size_t span =
            trial % 3 == 0 ? damaged.size() : std::min<std::size_t>(4096, damaged.size());
        for (int k = 0; k < 4; ++k) damaged[rng() % span] ^= char(1 << (rng() % 8));
        const std::string path = dir.file("flip.h5part");
        std::ofstream(path, std::ios::binary | std::ios::trunc)
            .write(damaged.data(), std::streamsize(damaged.size()));
        // Either readable or an IngestError; anything else (or a crash) fails the test.
        if (!openAndReadAll(path).empty()) ++refused;
    }
    EXPECT_GT(refused, 0) << "no damage was ever detected";
}

TEST(BadInput, WrongShapesTypesAndKinds) {
    TempDir dir;
    const std::string path = dir.file("shapes.h5part");
    {
        H5Builder b(path);
        b.group("/Step#0");  // mismatched lengths
        b.floats("/Step#0/x", {1, 2, 3}).floats("/Step#0/y", {1, 2}).floats("/Step#0/z", {1, 2, 3});
        b.group("/Step#1");  // rank 2 coordinate
        b.floats("/Step#1/x", {1, 2, 3, 4}, {2, 2})
            .floats("/Step#1/y", {1, 2})
            .floats("/Step#1/z", {1, 2});
        b.group("/Step#2");  // string coordinates
        b.strings("/Step#2/x", {"a", "b"}).floats("/Step#2/y", {1, 2}).floats("/Step#2/z", {1, 2});
        b.group("/Step#3");  // a group where a dataset belongs
        b.group("/Step#3/x").floats("/Step#3/y", {1, 2}).floats("/Step#3/z", {1, 2});
        b.group("/Step#4");  // no coordinates at all
        b.floats("/Step#4/mass", {1, 2});
        b.group("/Step#5");  // fine, with an id of the wrong length (ignored, warned)
        b.floats("/Step#5/x", {1, 2}).floats("/Step#5/y", {1, 2}).floats("/Step#5/z", {1, 2});
        b.int64s("/Step#5/id", {1, 2, 3});
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 6u);
    const std::pair<std::size_t, const char*> expected[] = {
        {0, "mismatched lengths"},
        {1, "rank 2"},
        {2, "holds strings"},
        {3, "is a group where a dataset was expected"},
        {4, "missing coordinates"}};
    for (const auto& [step, what] : expected) {
        ASSERT_TRUE(ds.step(step).problem) << "step " << step;
        EXPECT_NE(ds.step(step).problem->find(what), std::string::npos) << *ds.step(step).problem;
        try {
            ds.readStep(step);
            ADD_FAILURE() << "step " << step << " was read";
        } catch (const IngestError& e) {
            EXPECT_EQ(e.step(), std::optional<std::size_t>(step));
            EXPECT_NE(std::string(e.what()).find("/Step#" + std::to_string(step)),
                      std::string::npos)
                << e.what();
        }
    }
    EXPECT_FALSE(ds.step(5).problem);
    EXPECT_EQ(ds.readStep(5).count(), 2u);
    EXPECT_FALSE(ds.readStep(5).idsFromFile);
}

TEST(BadInput, ExternalLinksAreRefused) {
    TempDir dir;
    const std::string other = goodFile(dir, "other.h5part");
    const std::string path = dir.file("external.h5part");
    {
        H5Builder b(path);
        b.group("/Step#0");
        b.externalLink("/Step#0/x", other, "/Step#0/x");  // the target exists and would resolve
        b.floats("/Step#0/y", {1, 2}).floats("/Step#0/z", {1, 2});
        b.externalLink("/Step#1", other, "/Step#1");
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        ASSERT_TRUE(ds.step(i).problem);
        EXPECT_NE(ds.step(i).problem->find("external link"), std::string::npos)
            << *ds.step(i).problem;
        EXPECT_THROW(ds.readStep(i), IngestError);
    }
}

TEST(BadInput, SoftLinksWithinTheFileWork) {
    TempDir dir;
    const std::string path = dir.file("soft.h5part");
    {
        H5Builder b(path);
        b.floats("/data/x", {1, 2}).floats("/data/y", {3, 4}).floats("/data/z", {5, 6});
        b.group("/Step#0");
        b.softLink("/Step#0/x", "/data/x")
            .softLink("/Step#0/y", "/data/y")
            .softLink("/Step#0/z", "/data/z");
        b.group("/Step#1");
        b.softLink("/Step#1/x", "/nowhere").floats("/Step#1/y", {1}).floats("/Step#1/z", {1});
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_DOUBLE_EQ(ds.readStep(0).position(1).y, 4.0);
    ASSERT_TRUE(ds.step(1).problem);
}

TEST(BadInput, StepsAboveTheReadCapAreRefusedBeforeReading) {
    TempDir dir;
    const std::string path = dir.file("huge.h5part");
    {
        H5Builder b(path);
        b.group("/Step#0");
        const hsize_t n = hsize_t(1) << 40;  // declared, never written: the file stays tiny
        b.hugeFloats("/Step#0/x", {n}).hugeFloats("/Step#0/y", {n}).hugeFloats("/Step#0/z", {n});
    }
    EXPECT_LT(std::filesystem::file_size(path), 1u << 20);
    OpenOptions capped;
    capped.maxReadBytes = std::size_t(1) << 30;
    expectError(path, {"/Step#0", "(step 0)", "read cap of 1.00 GiB", "--max-read"}, capped);

    const std::string small = goodFile(dir, "small.h5part");
    capped.maxReadBytes = 1000;
    expectError(small, {"above the read cap", "PLUME_MAX_READ"}, capped);
    capped.maxReadBytes = 1 << 20;
    EXPECT_EQ(openAndReadAll(small, capped), "");
}

TEST(BadInput, ErrorMessagesNameFileObjectAndStep) {
    const IngestError e("/data/run.h5", "/Step#3/x", 3, "mismatched lengths");
    EXPECT_STREQ(e.what(), "/data/run.h5: /Step#3/x (step 3): mismatched lengths");
    EXPECT_STREQ(IngestError("f.h5", "", std::nullopt, "empty file").what(), "f.h5: empty file");
}
