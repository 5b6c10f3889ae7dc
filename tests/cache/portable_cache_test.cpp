// SPDX-License-Identifier: MIT
// A cache that serves the same files at any path (issue 17): the source key holds no absolute
// path, so a hard link, a copy with its times, a bind mount or another machine's mount of the
// same files finds the same entries, while a changed file still does not; the source record
// keeps every path it was used at, so `cache --prune --orphaned` judges a shared cache by all of
// them; a record of the old path-keyed form is an orphan. And the tiles of a step baked across
// processes: stored and loaded whole, refused when damaged or another bake's.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <span>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

void writeCloud(const fs::path& path, std::size_t n) {
    test::writeRandomCloud(path.string(), 2, n, 3, 0.0f, 1.0);
}

/// `to` gets `from`'s modification time (a copy made with cp -p, rsync -t).
void copyTimes(const fs::path& from, const fs::path& to) {
    struct stat st {};
    ASSERT_EQ(::stat(from.c_str(), &st), 0);
    const timespec times[2] = {st.st_atim, st.st_mtim};
    ASSERT_EQ(::utimensat(AT_FDCWD, to.c_str(), times, 0), 0);
}

nlohmann::json record(const fs::path& cacheRoot) {
    for (const auto& e : fs::recursive_directory_iterator(cacheRoot))
        if (e.path().filename() == "source.json") {
            std::ifstream in(e.path());
            return nlohmann::json::parse(in);
        }
    return {};
}

struct Files {
    test::TempDir dir;
    fs::path a = dir.path() / "a" / "run", b = dir.path() / "b" / "elsewhere";
    fs::path cache = dir.path() / "cache";
    Files() {
        fs::create_directories(a);
        fs::create_directories(b);
        writeCloud(a / "cloud.h5part", 2000);
    }
    cache::StepBaker baker(const ingest::Dataset& ds, cache::DiskCache& disk) {
        return cache::StepBaker(ds, ingest::planBake(ds, {.k = 4.0}), {{}, kernels::Backend::Tbb},
                                &disk);
    }
};

}  // namespace

TEST(PortableCache, TheSameFilesAtAnotherPathKeyTheSameAndAChangedFileDoesNot) {
    Files f;
    const ingest::Dataset atA = ingest::Dataset::open((f.a / "cloud.h5part").string());
    // A hard link in another folder: the same file under another path (as a bind mount shows it).
    fs::create_hard_link(f.a / "cloud.h5part", f.b / "cloud.h5part");
    const ingest::Dataset atB = ingest::Dataset::open((f.b / "cloud.h5part").string());
    EXPECT_NE(atA.source().path, atB.source().path);
    EXPECT_EQ(atA.source().key(), atB.source().key());
    EXPECT_EQ(atA.source().key().find(f.dir.path().string()), std::string::npos)
        << "the key holds a path: " << atA.source().key();
    // A copy that keeps the time: the same key (another machine's copy of the data).
    const fs::path c = f.dir.path() / "c";
    fs::create_directories(c);
    fs::copy_file(f.a / "cloud.h5part", c / "cloud.h5part");
    copyTimes(f.a / "cloud.h5part", c / "cloud.h5part");
    EXPECT_EQ(ingest::Dataset::open((c / "cloud.h5part").string()).source().key(),
              atA.source().key());
    // The same bytes at another time, or under another name, are another source.
    const fs::path d = f.dir.path() / "d";
    fs::create_directories(d);
    fs::copy_file(f.a / "cloud.h5part", d / "cloud.h5part");
    fs::last_write_time(d / "cloud.h5part",
                        fs::last_write_time(f.a / "cloud.h5part") + std::chrono::seconds(5));
    EXPECT_NE(ingest::Dataset::open((d / "cloud.h5part").string()).source().key(),
              atA.source().key());
    fs::copy_file(c / "cloud.h5part", c / "renamed.h5part");
    copyTimes(c / "cloud.h5part", c / "renamed.h5part");
    EXPECT_NE(ingest::Dataset::open((c / "renamed.h5part").string()).source().key(),
              atA.source().key());
}

TEST(PortableCache, ACacheBakedAtOnePathIsServedAtAnotherAndKnowsBoth) {
    Files f;
    {
        const ingest::Dataset ds = ingest::Dataset::open((f.a / "cloud.h5part").string());
        cache::DiskCache disk(f.cache);
        auto baker = f.baker(ds, disk);
        EXPECT_FALSE(baker.get(0).fromDisk);
        EXPECT_FALSE(baker.get(1).fromDisk);
    }
    fs::create_hard_link(f.a / "cloud.h5part", f.b / "cloud.h5part");
    {
        const ingest::Dataset ds = ingest::Dataset::open((f.b / "cloud.h5part").string());
        cache::DiskCache disk(f.cache);
        auto baker = f.baker(ds, disk);
        EXPECT_TRUE(baker.get(0).fromDisk);
        EXPECT_TRUE(baker.get(1).fromDisk);
        EXPECT_EQ(baker.densityBakes(), 0u);
    }
    const std::string pathA = fs::weakly_canonical(f.a / "cloud.h5part").string();
    const std::string pathB = fs::weakly_canonical(f.b / "cloud.h5part").string();
    cache::DiskCache disk(f.cache);
    auto sources = disk.list();
    ASSERT_EQ(sources.size(), 1u);
    EXPECT_EQ(sources[0].path, pathA);
    EXPECT_EQ(sources[0].paths, (std::vector<std::string>{pathA, pathB}));
    EXPECT_FALSE(sources[0].orphaned) << sources[0].orphanReason;
    // Gone from its first path, it is still used at the second: not an orphan.
    fs::remove(f.a / "cloud.h5part");
    sources = disk.list();
    EXPECT_FALSE(sources[0].orphaned) << sources[0].orphanReason;
    EXPECT_TRUE(disk.prune({.orphaned = true}).removed.empty());
    // --prune --source names any of its paths.
    EXPECT_EQ(disk.prune({.source = pathB, .dryRun = true}).removed.size(), 1u);
    // Gone from both: an orphan, named by the first path.
    fs::remove(f.b / "cloud.h5part");
    sources = disk.list();
    EXPECT_TRUE(sources[0].orphaned);
    EXPECT_NE(sources[0].orphanReason.find("cloud.h5part is gone"), std::string::npos)
        << sources[0].orphanReason;
}

TEST(PortableCache, ARecordKeyedByPathIsAnOrphan) {
    Files f;
    const ingest::Dataset ds = ingest::Dataset::open((f.a / "cloud.h5part").string());
    {
        cache::DiskCache disk(f.cache);
        f.baker(ds, disk).get(0);
    }
    nlohmann::json r = record(f.cache);
    ASSERT_TRUE(r.contains("seen"));
    r.erase("seen");  // what Plume wrote before keys were portable
    for (const auto& e : fs::recursive_directory_iterator(f.cache))
        if (e.path().filename() == "source.json") std::ofstream(e.path()) << r.dump();
    const auto sources = cache::DiskCache(f.cache).list();
    ASSERT_EQ(sources.size(), 1u);
    EXPECT_TRUE(sources[0].orphaned);
    EXPECT_NE(sources[0].orphanReason.find("older Plume"), std::string::npos)
        << sources[0].orphanReason;
}

TEST(PortableCache, ATileIsStoredWholeAndADamagedOrForeignOneIsRefused) {
    Files f;
    const ingest::Dataset ds = ingest::Dataset::open((f.a / "cloud.h5part").string());
    cache::DiskCache disk(f.cache);
    const cache::DensityParams p{0.1, 0.025, {0, 0, 0}};
    kernels::KdeBlocks b;
    b.origins = {{0, 8, 16}, {-8, 0, 0}};
    b.density.assign(2 * kernels::KdeBlocks::kVoxels, 0.0f);
    b.density[3] = 1.5f;
    b.density[700] = 2.5f;
    b.gradient.assign(6 * kernels::KdeBlocks::kVoxels, -0.25f);
    b.activeVoxels = 2;
    b.maxDensity = 2.5;
    EXPECT_GT(disk.storeTile(ds.source(), p, 1, 2, 3, b), 0u);
    const kernels::KdeBlocks back = disk.loadTile(ds.source(), p, 1, 2, 3);
    EXPECT_EQ(back.origins, b.origins);
    EXPECT_EQ(back.density, b.density);
    EXPECT_EQ(back.gradient, b.gradient);
    EXPECT_EQ(back.activeVoxels, 2u);
    EXPECT_EQ(back.maxDensity, 2.5);
    // Another step's name, a flipped byte, or a missing file: refused, naming the file.
    const fs::path at = disk.tilePath(ds.source(), p, 1, 2, 3);
    fs::copy_file(at, disk.tilePath(ds.source(), p, 4, 2, 3));
    EXPECT_THROW(disk.loadTile(ds.source(), p, 4, 2, 3), plume::Error);
    std::string bytes;
    {
        std::ifstream in(at, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    bytes[40] = char(bytes[40] ^ 1);
    std::ofstream(at, std::ios::binary | std::ios::trunc) << bytes;
    try {
        disk.loadTile(ds.source(), p, 1, 2, 3);
        ADD_FAILURE() << "a damaged tile was loaded";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find(at.string()), std::string::npos) << e.what();
    }
    disk.removeTiles(ds.source(), p, 1);
    EXPECT_FALSE(fs::exists(at));
    EXPECT_TRUE(fs::exists(disk.tilePath(ds.source(), p, 4, 2, 3)));  // another step's stays
    EXPECT_THROW(disk.loadTile(ds.source(), p, 1, 2, 3), plume::Error);
}
