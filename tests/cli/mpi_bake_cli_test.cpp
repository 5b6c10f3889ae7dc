// SPDX-License-Identifier: MIT
// plume bake under mpirun -n 2 (issue 17, label mpi): the cache two ranks fill equals the one
// process's, entry for entry and byte for byte (but the UUID OpenVDB stamps on every file); a step
// that fails on one rank is reported with the rank and the others go on; a rank killed mid-job
// leaves a cache that a rerun completes by baking only what is missing; a cache reached through a
// symlinked parent is served as it is; an error every rank meets at set-up is said once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <regex>

#include "CliRun.h"
#include "TestFiles.h"

namespace fs = std::filesystem;
using plume::test::countFiles;
using plume::test::runPlume;
using plume::test::scratch;

namespace {

/// `mpirun -n N plume ARGS`. Root may run Open MPI only when told so; two ranks on fewer cores
/// need oversubscription. Both go through Open MPI's environment (other MPIs ignore it).
plume::test::Result runMpi(int ranks, const std::string& args, const std::string& env = "") {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    ::setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
    const auto out = scratch() / "mpi-stdout", err = scratch() / "mpi-stderr";
    const std::string cmd = env + " " + PLUME_MPIEXEC + " -n " + std::to_string(ranks) + " " +
                            PLUME_BINARY + " " + args + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, plume::test::slurp(out),
            plume::test::slurp(err)};
}

const std::string& demoFile() {
    static const std::string path = [] {
        const auto dir = scratch() / "mpi-demo";
        const auto r =
            runPlume("demo karman --particles 3000 --steps 8 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

/// Every file under `root` (relative path -> bytes), temporaries and source records aside.
std::map<std::string, std::vector<char>> entries(const fs::path& root) {
    std::map<std::string, std::vector<char>> out;
    for (const auto& e : fs::recursive_directory_iterator(root))
        if (e.is_regular_file() &&
            (e.path().extension() == ".vdb" || e.path().extension() == ".bin"))
            out[fs::relative(e.path(), root).string()] = plume::test::fileBytes(e.path().string());
    return out;
}

/// Two entries hold the same bake: equal bytes but for the 36-character UUID OpenVDB's archive
/// header gives every file it writes (bytes 21-56: after magic, file version, library version
/// and the offsets flag) and the two checksums at the very end of the envelope that cover it.
/// (Two single-process bakes of one step differ exactly there too.)
/// The compact brick entries (.bin) carry no UUID: they must be equal byte for byte.
bool sameBake(const std::vector<char>& a, const std::vector<char>& b, bool vdb = true) {
    if (!vdb) return a == b;
    constexpr std::size_t kUuidAt = 21, kUuidEnd = 57, kSums = 16;
    if (a.size() != b.size() || a.size() < kUuidEnd + kSums) return false;
    return std::equal(a.begin(), a.begin() + kUuidAt, b.begin()) &&
           std::equal(a.begin() + kUuidEnd, a.end() - kSums, b.begin() + kUuidEnd);
}

bool sameCaches(const std::map<std::string, std::vector<char>>& a,
                const std::map<std::string, std::vector<char>>& b) {
    if (a.size() != b.size()) return false;
    for (const auto& [name, bytes] : a)
        if (!b.count(name) || !sameBake(bytes, b.at(name), name.ends_with(".vdb"))) return false;
    return true;
}

/// 100,000 particles in 2 steps: at --k 4 a step's held bake (~8.4 MB) exceeds --memory 7MiB while
/// its slabs fit, so each is baked in 7 slabs.
const std::string& slabbedFile() {
    static const std::string path = [] {
        const auto dir = scratch() / "mpi-synthetic";
        const auto r =
            runPlume("demo synthetic --particles 100000 --steps 2 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "synthetic.h5part").string();
    }();
    return path;
}

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

}  // namespace

TEST(MpiBakeCli, TwoRanksFillTheCacheOneProcessFillsEntryForEntry) {
    const auto one = scratch() / "mpi-cache-one", two = scratch() / "mpi-cache-two";
    // The vdb form with its gradient (bytes equal but for OpenVDB's UUID); the default compact
    // form, byte for byte, in the killed-rank test below.
    auto r =
        runPlume("bake " + demoFile() +
                 " --backend tbb --volume-format vdb --gradient --quiet --cache " + one.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    r = runMpi(2, "bake " + demoFile() +
                      " --backend tbb --volume-format vdb --gradient --stats --cache " +
                      two.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(count(r.out, "plume bake: "), 1u) << r.out;  // rank 0 alone speaks
    EXPECT_NE(r.out.find("baked 8 steps, 0 from the cache, 0 failed"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("ranks    2 on 1 node, 1 TBB thread each"), std::string::npos) << r.out;
    EXPECT_TRUE(std::regex_search(
        r.out, std::regex(R"(ranks    2: [0-9.]+ steps/s over all ranks \(8 steps)")))
        << r.out;
    EXPECT_TRUE(
        std::regex_search(r.out, std::regex(R"(busy     rank 0 [0-9.]+ s, rank 1 [0-9.]+ s)")))
        << r.out;
    EXPECT_EQ(count(r.out, " tbb "), 8u) << r.out;  // one --stats line per step
    EXPECT_NE(r.out.find("over all 8 steps (the normalisation reference)"), std::string::npos)
        << r.out;

    const auto a = entries(one), b = entries(two);
    EXPECT_EQ(a.size(), 16u);  // density + gradient per step
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [name, bytes] : a) {
        ASSERT_TRUE(b.count(name)) << name << " is missing from the 2-rank cache";
        EXPECT_TRUE(sameBake(bytes, b.at(name)))
            << name << " differs between 1 process and 2 ranks";
    }

    // A rerun on either side serves every step from the cache.
    r = runMpi(2, "bake " + demoFile() + " --backend tbb --volume-format vdb --gradient --cache " +
                      one.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked 0 steps, 8 from the cache"), std::string::npos) << r.out;
}

TEST(MpiBakeCli, AStepThatFailsOnOneRankIsReportedAndTheOthersGoOn) {
    plume::test::TempDir dir;
    const std::string path = dir.file("bad.h5part");
    {
        plume::test::H5Builder b(path);
        b.attribute("/", "SeedVolume", 1.0);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int s = 0; s < 6; ++s) {
            if (s == 3) {  // x, y and z of different lengths
                b.group("/Step#3");
                b.floats("/Step#3/x", {0.1f, 0.2f, 0.3f})
                    .floats("/Step#3/y", {0.1f})
                    .floats("/Step#3/z", {0.5f});
                continue;
            }
            std::vector<double> xyz(3 * 500);
            for (double& v : xyz) v = u(rng);
            plume::test::addH5PartStep(b, "/Step#" + std::to_string(s), xyz, 0.1 * s);
        }
    }
    const auto r = runMpi(2, "bake " + path + " --backend tbb --cache " + dir.file("cache"));
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_TRUE(std::regex_search(
        r.err, std::regex(R"(plume bake: rank [01]: step 3: .*mismatched lengths)")))
        << r.err;
    EXPECT_EQ(count(r.err, "plume bake: rank"), 1u) << r.err;
    EXPECT_NE(r.out.find("baked 5 steps, 0 from the cache, 1 failed"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(dir.file("cache"), ".bricks-u16.bin"), 5u);
}

TEST(MpiBakeCli, AKilledRankLeavesACacheThatARerunCompletes) {
    const auto cache = scratch() / "mpi-cache-killed";
    // The rank handed step 5 dies (SIGKILL) before baking it: the job ends with step 5 missing.
    auto r = runMpi(2, "bake " + demoFile() + " --backend tbb --quiet --cache " + cache.string(),
                    "PLUME_TEST_KILL_STEP=5");
    EXPECT_NE(r.rc, 0) << r.out << r.err;
    const std::size_t kept = countFiles(cache, ".bricks-u16.bin");
    EXPECT_LT(kept, 8u);
    EXPECT_EQ(countFiles(cache, "step000005.bricks-u16.bin"), 0u);
    r = runMpi(2, "bake " + demoFile() + " --backend tbb --quiet --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked " + std::to_string(8 - kept) + " steps, " + std::to_string(kept) +
                         " from the cache"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 8u);
    EXPECT_EQ(countFiles(cache, ".tmp"), 0u) << "a temporary of the killed job is left";
    // The same cache as one process bakes.
    const auto fresh = scratch() / "mpi-cache-killed-ref";
    ASSERT_EQ(
        runPlume("bake " + demoFile() + " --backend tbb --quiet --cache " + fresh.string()).rc, 0);
    EXPECT_EQ(entries(cache).size(), 8u);
    EXPECT_TRUE(sameCaches(entries(cache), entries(fresh)));  // the brick entries byte for byte
}

TEST(MpiBakeCli, ACacheReachedThroughASymlinkedParentIsServed) {
    plume::test::TempDir dir;
    const fs::path real = dir.path() / "real", link = dir.path() / "link";
    fs::create_directories(real);
    fs::copy_file(demoFile(), real / "karman.h5part");
    auto r = runMpi(2, "bake " + (real / "karman.h5part").string() +
                           " --backend tbb --quiet --cache " + (real / "cache").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked 8 steps"), std::string::npos) << r.out;
    fs::create_directory_symlink(real, link);
    r = runMpi(2, "bake " + (link / "karman.h5part").string() + " --backend tbb --quiet --cache " +
                      (link / "cache").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked 0 steps, 8 from the cache"), std::string::npos) << r.out;
    r = runPlume("play " + (link / "karman.h5part").string() +
                 " --headless --no-prefetch --backend tbb --cache " + (link / "cache").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("8 loaded from disk"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("0 baked"), std::string::npos) << r.out;
}

TEST(MpiBakeCli, AStepBakedInSlabsIsSpreadOverTheRanksAndEqualsTheOneProcessBake) {
    // The compact form (byte for byte) and the vdb form with its gradient (but for the UUID).
    for (const std::string flags : {std::string("--memory 7MiB"),
                                    std::string("--volume-format vdb --gradient --memory 28MiB")}) {
        SCOPED_TRACE(flags);
        const std::string tag = std::to_string(std::hash<std::string>{}(flags) % 1000);
        const auto one = scratch() / ("mpi-slabs-one-" + tag),
                   two = scratch() / ("mpi-slabs-two-" + tag);
        const std::string args = "bake " + slabbedFile() + " --k 4 --backend tbb " + flags;
        auto r = runPlume(args + " --stats --cache " + one.string());
        ASSERT_EQ(r.rc, 0) << r.out << r.err;
        EXPECT_EQ(count(r.out, "slabs along x"), 2u) << r.out;
        r = runMpi(2, args + " --stats --cache " + two.string());
        ASSERT_EQ(r.rc, 0) << r.out << r.err;
        EXPECT_NE(r.out.find("baked 2 steps, 0 from the cache, 0 failed"), std::string::npos)
            << r.out;
        EXPECT_EQ(count(r.out, "passes over the step on "), 2u) << r.out;  // slabs spread
        const auto a = entries(one), b = entries(two);
        EXPECT_EQ(a.size(), flags.find("gradient") != std::string::npos ? 4u : 2u);
        EXPECT_TRUE(sameCaches(a, b)) << "the 2-rank cache differs from the one process's";
        EXPECT_EQ(countFiles(two, ".tile"), 0u) << "tiles were left behind";
    }
    // The slabbed bake is the held one: the same maximum as a bake without a bound.
    const auto held = scratch() / "mpi-slabs-held";
    auto r =
        runPlume("bake " + slabbedFile() + " --k 4 --backend tbb --quiet --cache " + held.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string maxLine = "max rho  160.581 over all 2 steps";
    EXPECT_NE(r.out.find(maxLine), std::string::npos) << r.out;
    r = runMpi(2, "bake " + slabbedFile() + " --k 4 --backend tbb --memory 7MiB --quiet --cache " +
                      (scratch() / "mpi-slabs-again").string());
    EXPECT_NE(r.out.find(maxLine), std::string::npos) << r.out;
}

TEST(MpiBakeCli, ARankKilledAmongTheSlabsLeavesACacheThatARerunCompletes) {
    const auto cache = scratch() / "mpi-slabs-killed", one = scratch() / "mpi-slabs-killed-one";
    const std::string args =
        "bake " + slabbedFile() + " --k 4 --backend tbb --memory 7MiB --quiet --cache ";
    auto r = runMpi(2, args + cache.string(), "PLUME_TEST_KILL_TILE=5");
    EXPECT_NE(r.rc, 0) << r.out << r.err;
    r = runMpi(2, args + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("baked 2 steps, 0 from the cache"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".tile"), 0u) << "the killed job's tiles were left behind";
    r = runPlume(args + one.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(sameCaches(entries(one), entries(cache)));
    r = runMpi(2, args + cache.string());
    EXPECT_NE(r.out.find("baked 0 steps, 2 from the cache"), std::string::npos) << r.out;
}

TEST(MpiBakeCli, ACacheBakedAtOnePathIsServedAtAnother) {
    // Baked at a/, then used at b/ through a hard link of the data and a copy of the cache (how
    // another machine's mount shows the same files: another path, the same names, sizes and
    // times), and at c/ through a bind mount of a/ where the machine allows one (unshare -rm).
    plume::test::TempDir dir;
    const fs::path a = dir.path() / "a", b = dir.path() / "b", c = dir.path() / "c";
    fs::create_directories(a / "data");
    fs::create_directories(b / "data");
    fs::create_directories(c);
    fs::copy_file(demoFile(), a / "data" / "karman.h5part");
    auto r = runMpi(2, "bake " + (a / "data" / "karman.h5part").string() +
                           " --backend tbb --quiet --cache " + (a / "cache").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    fs::create_hard_link(a / "data" / "karman.h5part", b / "data" / "karman.h5part");
    fs::copy(a / "cache", b / "cache", fs::copy_options::recursive);
    auto play = [](const fs::path& root) {
        return "play " + (root / "data" / "karman.h5part").string() +
               " --headless --no-prefetch --backend tbb --cache " + (root / "cache").string();
    };
    r = runPlume(play(b));
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("8 loaded from disk"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("0 baked"), std::string::npos) << r.out;
    r = runPlume("cache --list --cache " + (b / "cache").string());
    EXPECT_NE(r.out.find("also used at " + fs::canonical(b / "data" / "karman.h5part").string()),
              std::string::npos)
        << r.out;
    if (std::system("unshare -rm true >/dev/null 2>&1") != 0) {
        std::printf("(no bind mount here: unshare -rm is refused; the hard link stood in)\n");
        return;
    }
    const auto out = scratch() / "bind-stdout";
    const std::string cmd = "unshare -rm sh -c 'mount --bind " + a.string() + " " + c.string() +
                            " && " + PLUME_BINARY + " " + play(c) + "' >" + out.string() + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << plume::test::slurp(out);
    const std::string text = plume::test::slurp(out);
    EXPECT_NE(text.find("8 loaded from disk"), std::string::npos) << text;
    EXPECT_NE(text.find("0 baked"), std::string::npos) << text;
}

TEST(MpiBakeCli, AnErrorEveryRankMeetsIsSaidOnce) {
    const auto r = runMpi(2, "bake " + (scratch() / "no-such-file.h5part").string() + " --cache " +
                                 (scratch() / "mpi-cache-none").string());
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_EQ(count(r.err, "plume: error:"), 1u) << r.err;
    EXPECT_NE(r.err.find("no-such-file.h5part"), std::string::npos) << r.err;
}

TEST(MpiBakeCli, ThreadsPerRankAndARank0ThatOnlyServes) {
    const auto cache = scratch() / "mpi-cache-serves";
    auto r = runMpi(
        2, "bake " + demoFile() + " --backend tbb --threads 3 --stats --cache " + cache.string(),
        "PLUME_MPI_ROOT_SERVES_ONLY=1");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("ranks    2 on 1 node, 3 TBB threads each; rank 0 only serves the queue"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("baked 8 steps, 0 from the cache, 0 failed"), std::string::npos) << r.out;
    // Every step was baked by rank 1: the stats lines end in its number, and rank 0 was never busy.
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(busy     rank 0 0\.00 s, rank 1 )")))
        << r.out;
    EXPECT_EQ(count(r.out, " tbb     1\n"), 8u) << r.out;
}

TEST(MpiBakeCli, MemoryIsEachRanksLimitForAStep) {
    // 300 KiB holds neither a 3000-particle step's held bake nor one 8-voxel slab of it in the
    // half of the bound a slab may take: every step fails alone, naming --memory, in one process
    // and on every rank (each rank streams and cuts it as one process does), and nothing is
    // written.
    const auto cache = scratch() / "mpi-cache-memory";
    const std::string args =
        "bake " + demoFile() + " --backend tbb --memory 300KiB --quiet --cache " + cache.string();
    auto r = runPlume(args);
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_EQ(count(r.err, "raise --memory"), 8u) << r.err;
    r = runMpi(2, args);
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_EQ(count(r.err, "raise --memory"), 8u) << r.err;
    EXPECT_TRUE(std::regex_search(
        r.err,
        std::regex(
            R"(plume bake: rank [01]: step 7: .*150\.00 KiB a slab may take of the bound: raise --memory)")))
        << r.err;
    EXPECT_NE(r.out.find("baked 0 steps, 0 from the cache, 8 failed"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".vdb") + countFiles(cache, ".bin"), 0u);
}
