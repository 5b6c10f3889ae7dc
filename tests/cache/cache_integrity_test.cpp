// SPDX-License-Identifier: MIT
// Fault injection against the disk cache (issue 12): every byte of an entry is covered by its
// envelope, old-format and damaged entries are rebaked, a full disk / short write / unwritable
// folder / kill -9 never publishes a partial entry and the bake goes on from memory with one
// warning, stale temporaries are removed, the index is derived from the entries, and a source
// rewritten in place (same size, mtime restored) is never served from the cache.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <fstream>
#include <random>
#include <span>

#include "AtomicFile.h"
#include "BinaryEntry.h"
#include "TestFiles.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

std::string writeCloud(const std::string& path, std::size_t steps, std::size_t n,
                       std::uint32_t seed = 7) {
    return test::writeRandomCloud(path, steps, n, seed, 0.0f, 0.5);
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}
void spit(const fs::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << bytes;
}
bool anyContains(const std::vector<std::string>& lines, const std::string& what) {
    for (const auto& l : lines)
        if (l.find(what) != std::string::npos) return true;
    return false;
}

struct Fixture {
    test::TempDir dir;
    std::string file;
    ingest::Dataset ds;
    ingest::BakePlan plan;
    fs::path root;
    cache::DiskCache disk;
    std::vector<char> sourceBytes;  // no fault may touch the source file
    bool sourceRewritten = false;   // set by the tests that rewrite it on purpose
    explicit Fixture(std::size_t n = 3000, fs::path cacheRoot = {})
        : file(writeCloud(dir.file("cloud.h5part"), 3, n)),
          ds(ingest::Dataset::open(file)),
          plan(ingest::planBake(ds, {.k = 4.0})),
          root(cacheRoot.empty() ? dir.path() / "cache" : cacheRoot),
          disk(root),
          sourceBytes(test::fileBytes(file)) {}
    ~Fixture() {
        if (!sourceRewritten) {
            EXPECT_EQ(test::fileBytes(file), sourceBytes) << "the source file changed";
        }
    }
    cache::StepBaker baker(bool gradient = false) {
        return cache::StepBaker(ds, plan, {{.gradient = gradient}, kernels::Backend::Tbb}, &disk);
    }
    fs::path density(std::size_t step) {
        return disk.entryPath(ds.source(), baker().params(), step, cache::Product::Density);
    }
};

struct ClearFault {
    ~ClearFault() { cache::testing::injectWriteFault(std::nullopt); }
};

}  // namespace

TEST(CacheIntegrity, EveryByteOfAnEntryIsCoveredByItsEnvelope) {
    Fixture f;
    auto baker = f.baker();
    const double truth = baker.get(0).step.meta.maxDensity;
    const fs::path d = f.density(0);
    const std::string good = slurp(d);
    ASSERT_GT(good.size(), 200u);
    // Positions all over the file, the whole trailer, and the density maximum in the grid's own
    // metadata (a flipped bit there once normalised the picture by 3.5e79).
    std::vector<std::size_t> at;
    for (std::size_t k = 0; k < 97; ++k) at.push_back(k * (good.size() - 1) / 96);
    for (std::size_t k = good.size() - 48; k < good.size(); ++k) at.push_back(k);
    const std::size_t meta = good.find("plume_max_density");
    ASSERT_NE(meta, std::string::npos);
    for (std::size_t k = meta; k < meta + 40 && k < good.size(); ++k) at.push_back(k);
    for (std::size_t pos : at) {
        std::string bad = good;
        bad[pos] = char(bad[pos] ^ 0x10);
        spit(d, bad);
        std::vector<std::string> warnings;
        EXPECT_FALSE(f.disk.load(f.ds.source(), baker.params(), 0, false, &warnings))
            << "bit flipped at " << pos;
        ASSERT_EQ(warnings.size(), 1u) << pos;
        EXPECT_NE(warnings[0].find(d.string()), std::string::npos);
    }
    spit(d, good);
    const auto back = f.disk.load(f.ds.source(), baker.params(), 0, false);
    ASSERT_TRUE(back);
    EXPECT_DOUBLE_EQ(back->meta.maxDensity, truth);
}

TEST(CacheIntegrity, DamagedLengthFieldsAreRefusedBeforeAnyAllocation) {
    Fixture f;
    auto baker = f.baker();
    baker.get(0);
    const fs::path d = f.density(0);
    const std::string good = slurp(d);
    const std::size_t trailer = good.size() - 48;
    for (std::size_t field : {16u, 24u}) {  // payload bytes, meta bytes
        SCOPED_TRACE(field);
        std::string bad = good;
        const std::uint64_t huge = 7ull << 30;  // 7 GiB
        std::memcpy(bad.data() + trailer + field, &huge, 8);
        spit(d, bad);
        std::vector<std::string> warnings;
        EXPECT_FALSE(f.disk.load(f.ds.source(), baker.params(), 0, false, &warnings));
        ASSERT_EQ(warnings.size(), 1u);
        EXPECT_NE(warnings[0].find("lengths in its envelope"), std::string::npos) << warnings[0];
    }
    // A whole random tail (a torn write of another program) and a truncation at every tenth.
    for (std::size_t cut = 0; cut < good.size(); cut += good.size() / 10 + 1) {
        spit(d, good.substr(0, cut));
        EXPECT_FALSE(f.disk.load(f.ds.source(), baker.params(), 0, false, nullptr)) << cut;
    }
}

TEST(CacheIntegrity, EntriesOfTheOldFormatAreRebakedNotTrusted) {
    Fixture f;
    auto baker = f.baker();
    const auto first = baker.get(1);
    const fs::path d = f.density(1);
    const std::string good = slurp(d);
    std::uint64_t payload = 0, meta = 0;
    std::memcpy(&payload, good.data() + good.size() - 32, 8);
    std::memcpy(&meta, good.data() + good.size() - 24, 8);
    ASSERT_EQ(payload + meta + 48, good.size());
    spit(d, good.substr(0, payload));  // the plain .vdb an earlier Plume wrote
    std::vector<std::string> warnings;
    EXPECT_FALSE(f.disk.load(f.ds.source(), baker.params(), 1, false, &warnings));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("older Plume"), std::string::npos) << warnings[0];
    const auto rebaked = baker.get(1);
    EXPECT_FALSE(rebaked.fromDisk);
    EXPECT_EQ(rebaked.step.blocks.activeVoxels, first.step.blocks.activeVoxels);
    EXPECT_TRUE(baker.get(1).fromDisk);
}

TEST(CacheIntegrity, EntriesStayPlainOpenVdbFilesForOtherTools) {
    Fixture f;
    auto baker = f.baker(true);
    baker.get(0);
    const fs::path d = f.density(0);
    if (std::system("command -v vdb_print >/dev/null 2>&1") != 0)
        GTEST_SKIP()
            << "vdb_print is not installed (Debian: libopenvdb-tools; tools/setup.sh installs it)";
    const fs::path out = f.dir.path() / "vdb_print.txt";
    for (const auto& product : {cache::Product::Density, cache::Product::Gradient}) {
        const fs::path entry = f.disk.entryPath(f.ds.source(), baker.params(), 0, product);
        const std::string cmd =
            "vdb_print -l '" + entry.string() + "' >'" + out.string() + "' 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(out);
        EXPECT_NE(slurp(out).find(cache::productName(product)), std::string::npos) << slurp(out);
    }
}

TEST(CacheIntegrity, AFullDiskPublishesNothingAndTheBakeGoesOnFromMemoryWithOneWarning) {
    ClearFault clear;
    Fixture f;
    auto baker = f.baker(true);
    cache::testing::injectWriteFault(cache::testing::WriteFault{4096, ENOSPC, false});
    const cache::StepOutcome a = baker.get(0);
    EXPECT_FALSE(a.fromDisk);
    EXPECT_GT(a.step.blocks.activeVoxels, 0u);
    EXPECT_EQ(a.bytesWritten, 0u);
    ASSERT_TRUE(anyContains(a.warnings, "no space left on the device"))
        << (a.warnings.empty() ? "" : a.warnings[0]);
    EXPECT_TRUE(anyContains(a.warnings, "going on from memory"));
    const cache::StepOutcome b = baker.get(1);  // said once
    EXPECT_FALSE(anyContains(b.warnings, "no space"));
    EXPECT_EQ(b.bytesWritten, 0u);
    EXPECT_EQ(test::filesNamed(f.root, ".vdb"), 0u) << "no entry, whole or partial, is published";
    EXPECT_EQ(test::filesNamed(f.root, ".tmp."), 0u) << "no temporary is left behind";
    EXPECT_TRUE(f.disk.writesFailed());
    // The error itself names the entry and the reason.
    cache::testing::injectWriteFault(cache::testing::WriteFault{100, ENOSPC, false});
    cache::DiskCache other(f.root);
    try {
        other.store(f.ds.source(), baker.params(), 3, a.step);
        FAIL() << "the store should have failed";
    } catch (const cache::CacheWriteError& e) {
        EXPECT_EQ(e.error(), ENOSPC);
        EXPECT_NE(std::string(e.what()).find("step000000.gradient.vdb"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("no space left on the device ("), std::string::npos)
            << e.what();
    }
    // A short write (0 bytes accepted, no errno) is caught too.
    cache::testing::injectWriteFault(cache::testing::WriteFault{10, 0, false});
    EXPECT_THROW(other.store(f.ds.source(), baker.params(), 3, a.step), cache::CacheWriteError);
    EXPECT_EQ(test::filesNamed(f.root, ".vdb"), 0u);
}

TEST(CacheIntegrity, ARealFullFileSystemPublishesNothing) {
    test::TempDir mnt;
    if (::geteuid() != 0 || ::mount("tmpfs", mnt.path().c_str(), "tmpfs", 0, "size=64k") != 0)
        GTEST_SKIP()
            << "cannot mount a small tmpfs here (needs root): the injected ENOSPC test covers it";
    struct Unmount {
        const fs::path& p;
        ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
    } unmount{mnt.path()};
    Fixture f(20000, mnt.path() / "cache");
    auto baker = f.baker(true);
    const cache::StepOutcome a = baker.get(0);
    EXPECT_GT(a.step.blocks.activeVoxels, 0u);
    ASSERT_TRUE(anyContains(a.warnings, "no space left on the device"))
        << (a.warnings.empty() ? "" : a.warnings[0]);
    EXPECT_EQ(test::filesNamed(f.root, ".vdb"), 0u);
    EXPECT_EQ(test::filesNamed(f.root, ".tmp."), 0u);
}

TEST(CacheIntegrity, AnUnwritableCacheGoesOnFromMemoryWithOneWarning) {
    test::TempDir dir;
    spit(dir.path() / "a-file", "not a folder");
    Fixture f(3000, dir.path() / "a-file" / "cache");  // ENOTDIR, whoever runs the test
    auto baker = f.baker();
    const cache::StepOutcome a = baker.get(0);
    EXPECT_GT(a.step.blocks.activeVoxels, 0u);
    ASSERT_EQ(a.warnings.size(), 1u);
    EXPECT_NE(a.warnings[0].find("cannot create the cache folder"), std::string::npos)
        << a.warnings[0];
    EXPECT_TRUE(baker.get(1).warnings.empty());
    EXPECT_TRUE(baker.get(2).warnings.empty());
}

TEST(CacheIntegrity, KillMinusNineMidWriteLeavesNoEntryAndItsTemporaryIsRemovedLater) {
    Fixture f;
    auto baker = f.baker();
    const fs::path d = f.density(0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {  // no OpenVDB or TBB in the child: just the writer, killed mid-file
        cache::testing::injectWriteFault(cache::testing::WriteFault{5000, ENOSPC, true});
        const std::string payload(100000, 'p');
        try {
            cache::writeEntry(d, cache::EntryKind::Density, payload, "{}");
        } catch (...) {
        }
        ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
    EXPECT_FALSE(fs::exists(d));
    ASSERT_EQ(test::filesNamed(f.root, ".tmp."), 1u) << "the killed writer's temporary";
    // A live writer's temporary (locked) of the same age stays.
    const fs::path live = d.string() + ".tmp.live";
    const int fd = ::open(live.c_str(), O_CREAT | O_WRONLY, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX), 0);
    for (const auto& e : fs::directory_iterator(d.parent_path()))
        fs::last_write_time(e.path(), fs::file_time_type::clock::now() - std::chrono::minutes(5));
    cache::DiskCache fresh(f.root);  // a new process opening the cache
    std::vector<std::string> warnings;
    EXPECT_FALSE(fresh.load(f.ds.source(), baker.params(), 0, false, &warnings));
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(test::filesNamed(f.root, ".tmp."), 1u) << "only the live writer's temporary is left";
    EXPECT_TRUE(fs::exists(live));
    ::close(fd);
    EXPECT_FALSE(baker.get(0).fromDisk);
    EXPECT_TRUE(baker.get(0).fromDisk);
}

TEST(CacheIntegrity, TheIndexIsDerivedFromTheEntriesOfEveryWriter) {
    Fixture f;
    auto a = f.baker();
    cache::DiskCache second(f.root);  // another process (or machine) writing the same cache
    cache::StepBaker b(f.ds, f.plan, {{}, kernels::Backend::Tbb}, &second);
    const double m0 = a.get(0).step.meta.maxDensity;
    const double m1 = b.get(1).step.meta.maxDensity;
    EXPECT_FALSE(f.disk.index(f.ds.source(), a.params()).allStepsMax());
    const double m2 = b.get(2).step.meta.maxDensity;
    const cache::BakeIndex idx = cache::DiskCache(f.root).index(f.ds.source(), a.params());
    ASSERT_TRUE(idx.allStepsMax());
    EXPECT_DOUBLE_EQ(*idx.allStepsMax(), std::max({m0, m1, m2}));
    EXPECT_EQ(idx.stepCount, 3u);
    EXPECT_DOUBLE_EQ(idx.maxDensity.at(1), m1);
    EXPECT_EQ(test::filesNamed(f.root, "index.json"), 0u)
        << "nothing but the entries is written per step";
    // A damaged entry does not count; a removed one neither.
    std::string bytes = slurp(f.density(1));
    bytes[bytes.size() - 60] ^= 1;
    spit(f.density(1), bytes);
    fs::remove(f.density(2));
    const cache::BakeIndex after = f.disk.index(f.ds.source(), a.params());
    EXPECT_EQ(after.maxDensity.size(), 1u);
    EXPECT_FALSE(after.allStepsMax());
}

TEST(CacheIntegrity, AFileEditedInPlaceWithItsMtimeRestoredIsNotServed) {
    Fixture f;
    const std::string before = slurp(f.file);
    auto baker = f.baker();
    baker.get(0);
    EXPECT_TRUE(baker.get(0).fromDisk);
    struct stat st {};
    ASSERT_EQ(::stat(f.file.c_str(), &st), 0);
    // Rewrite the same file with other positions: same size, then the old mtime put back.
    f.sourceRewritten = true;
    writeCloud(f.file, 3, 3000, /*seed=*/99);
    ASSERT_EQ(fs::file_size(f.file), before.size());
    const timespec times[2] = {st.st_atim, st.st_mtim};
    ASSERT_EQ(::utimensat(AT_FDCWD, f.file.c_str(), times, 0), 0);
    const ingest::Dataset reopened = ingest::Dataset::open(f.file);
    EXPECT_EQ(reopened.source().size, f.ds.source().size);
    EXPECT_EQ(reopened.source().mtimeNs, f.ds.source().mtimeNs);
    EXPECT_NE(reopened.source().key(), f.ds.source().key());
    cache::StepBaker again(reopened, f.plan, {{}, kernels::Backend::Tbb}, &f.disk);
    EXPECT_FALSE(again.get(0).fromDisk) << "the stale entry was served";
}

TEST(CacheIntegrity, ARewrittenSeriesMemberWithTheSameSizeIsNotServed) {
    test::TempDir dir;
    auto writeSnap = [&](std::size_t step, double shift) {
        char name[32];
        std::snprintf(name, sizeof name, "snap_%03zu.hdf5", step);
        test::H5Builder b(dir.file(name));
        b.group("/Header");
        b.attributeArray("/Header", "NumPart_ThisFile", {0, 50, 0, 0, 0, 0}, H5T_STD_I32LE);
        b.attributeArray("/Header", "NumPart_Total", {0, 50, 0, 0, 0, 0}, H5T_STD_U32LE);
        b.attributeArray("/Header", "MassTable", {0, 1, 0, 0, 0, 0});
        b.attribute("/Header", "Time", 1.0 + double(step));
        std::vector<double> xyz, ids;
        for (int k = 0; k < 50; ++k) {
            xyz.insert(xyz.end(), {shift + 0.01 * k, 0.02 * (k % 7), 0.03 * (k % 5)});
            ids.push_back(k);
        }
        b.numbers("/PartType1/Coordinates", xyz, {50, 3}, H5T_IEEE_F64LE);
        b.numbers("/PartType1/ParticleIDs", ids, {}, H5T_STD_U64LE);
        return dir.file(name);
    };
    writeSnap(0, 0.0);
    const std::string member = writeSnap(1, 0.0);
    const ingest::Dataset ds = ingest::Dataset::open(dir.path());
    ASSERT_EQ(ds.stepCount(), 2u);
    const ingest::BakePlan plan = ingest::planBake(ds, {.k = 4.0});
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBaker baker(ds, plan, {{}, kernels::Backend::Tbb}, &disk);
    baker.get(1);
    ASSERT_TRUE(baker.get(1).fromDisk);
    struct stat st {};
    ASSERT_EQ(::stat(member.c_str(), &st), 0);
    const auto size = fs::file_size(member);
    writeSnap(1, 0.25);
    ASSERT_EQ(fs::file_size(member), size);
    const timespec times[2] = {st.st_atim, st.st_mtim};
    ASSERT_EQ(::utimensat(AT_FDCWD, member.c_str(), times, 0), 0);
    const ingest::Dataset reopened = ingest::Dataset::open(dir.path());
    EXPECT_NE(reopened.source().key(), ds.source().key());
    cache::StepBaker again(reopened, plan, {{}, kernels::Backend::Tbb}, &disk);
    EXPECT_FALSE(again.get(1).fromDisk) << "the stale step was served";
}

TEST(CacheIntegrity, ListAndPruneKnowSourcesTheirProductsAndOrphans) {
    Fixture f;
    auto baker = f.baker(true);
    baker.get(0);
    baker.get(1);
    auto sources = f.disk.list();
    ASSERT_EQ(sources.size(), 1u);
    EXPECT_EQ(sources[0].path, f.ds.source().path);
    EXPECT_EQ(sources[0].steps, 2u);
    EXPECT_EQ(sources[0].products["density"], 2u);
    EXPECT_EQ(sources[0].products["gradient"], 2u);
    EXPECT_FALSE(sources[0].orphaned) << sources[0].orphanReason;
    EXPECT_GT(sources[0].bytes, 0u);
    // Nothing selected: nothing removed. The source changes: it is an orphan and goes.
    EXPECT_TRUE(f.disk.prune({.orphaned = true}).removed.empty());
    f.sourceRewritten = true;
    writeCloud(f.file, 3, 3001);
    sources = f.disk.list();
    ASSERT_EQ(sources.size(), 1u);
    EXPECT_TRUE(sources[0].orphaned);
    EXPECT_NE(sources[0].orphanReason.find("changed"), std::string::npos)
        << sources[0].orphanReason;
    const auto dry = f.disk.prune({.orphaned = true, .dryRun = true});
    EXPECT_EQ(dry.removed.size(), 1u);
    EXPECT_EQ(f.disk.list().size(), 1u);
    const auto report = f.disk.prune({.orphaned = true});
    EXPECT_EQ(report.removed.size(), 1u);
    EXPECT_GT(report.bytesFreed, 0u);
    EXPECT_TRUE(f.disk.list().empty());
}

TEST(CacheIntegrity, PruneBySizeKeepsTheMostRecentlyUsedSources) {
    test::TempDir dir;
    cache::DiskCache disk(dir.path() / "cache");
    std::vector<std::string> files;
    for (int k = 0; k < 3; ++k) {
        files.push_back(writeCloud(dir.file("c" + std::to_string(k) + ".h5part"), 1, 2000,
                                   std::uint32_t(k + 1)));
        const ingest::Dataset ds = ingest::Dataset::open(files.back());
        cache::StepBaker b(ds, ingest::planBake(ds, {.k = 4.0}), {{}, kernels::Backend::Tbb},
                           &disk);
        b.get(0);
    }
    auto sources = disk.list();
    ASSERT_EQ(sources.size(), 3u);
    // Make the first source the least recently used.
    for (const auto& s : sources)
        if (s.path.ends_with("c0.h5part"))
            fs::last_write_time(s.folder / "source.json",
                                fs::file_time_type::clock::now() - std::chrono::hours(48));
    const auto byAge = disk.prune({.olderThan = std::chrono::hours(24), .dryRun = true});
    ASSERT_EQ(byAge.removed.size(), 1u);
    EXPECT_TRUE(byAge.removed[0].path.ends_with("c0.h5part"));
    std::uintmax_t two = 0;
    for (const auto& s : disk.list())
        if (!s.path.ends_with("c0.h5part")) two += s.bytes;
    const auto bySize = disk.prune({.maxBytes = two});
    ASSERT_EQ(bySize.removed.size(), 1u);
    EXPECT_TRUE(bySize.removed[0].path.ends_with("c0.h5part"));
    const auto bySource = disk.prune({.source = files[1]});
    ASSERT_EQ(bySource.removed.size(), 1u);
    EXPECT_EQ(disk.list().size(), 1u);
}
