// SPDX-License-Identifier: MIT
// Outputs never overwrite inputs (issue 12, item 1): every path plume writes (PNG, frames, movie,
// scene, screenshot, the demo's --out) that is an input (the file, a series member, by a link or
// a hard link, the cache folder) is refused before any work, and an output that cannot be written
// says why. Each case: exit status 1, the message names the output, the input and the flag, and
// the input is byte-identical afterwards.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "CliRun.h"
#include "TestFiles.h"

using plume::test::fileBytes;
using plume::test::Result;
using plume::test::runPlume;
using plume::test::scratch;

namespace fs = std::filesystem;

namespace {

/// A folder of its own per test under the run's scratch folder.
fs::path folder(const std::string& name) {
    const fs::path dir = scratch() / ("outputs-" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

/// A small H5Part file of two steps of three particles.
std::string particleFile(const fs::path& dir, const std::string& name = "run.h5part") {
    const std::string path = (dir / name).string();
    plume::test::H5Builder b(path);
    plume::test::addH5PartStep(b, "/Step#0", {0, 0, 0, 1, 0, 0, 0, 1, 0}, 0.0);
    plume::test::addH5PartStep(b, "/Step#1", {0, 0, 1, 1, 0, 1, 0, 1, 1}, 0.5);
    return path;
}

/// A PartType snapshot (one gas type of three particles) at `path`.
void snapshot(const std::string& path, double time) {
    plume::test::H5Builder b(path);
    b.group("/Header");
    b.attributeArray("/Header", "NumPart_ThisFile", {3, 0, 0, 0, 0, 0}, H5T_STD_I32LE);
    b.attributeArray("/Header", "MassTable", {0, 0, 0, 0, 0, 0});
    b.attribute("/Header", "Time", time);
    b.numbers("/PartType0/Coordinates", {0, 0, 0, 1, 0, 0, 0, 1, 0}, {3, 3}, H5T_IEEE_F32LE);
    b.numbers("/PartType0/ParticleIDs", {1, 2, 3}, {}, H5T_STD_U64LE);
}

/// A PartType series `dir/snaps` of two snapshots named `PREFIX0SUFFIX`, `PREFIX1SUFFIX`.
fs::path series(const fs::path& dir, const std::string& prefix, const std::string& suffix) {
    const fs::path snaps = dir / "snaps";
    fs::create_directories(snaps);
    for (int i = 0; i < 2; ++i)
        snapshot((snaps / (prefix + std::to_string(i) + suffix)).string(), 0.5 * (i + 1));
    return snaps;
}

/// Refused: exit status 1, the message names `output`, `input` and `flag`, and `file` (by default
/// `input`), whose bytes were `before`, is unchanged.
void expectRefused(const Result& r, const std::string& output, const std::string& input,
                   const std::string& flag, const std::vector<char>& before,
                   std::string file = {}) {
    if (file.empty()) file = input;
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find(output), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(input), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(flag + " "), std::string::npos) << r.err;
    EXPECT_EQ(fileBytes(file), before) << file << " changed";
}

std::string cacheFlag(const fs::path& dir) {
    return " --cache " + (dir / "cache").string();
}

/// `plume render FILE MORE --size 32x32 -o OUT` with the cache in `dir/cache`.
Result renderTo(const std::string& file, const std::string& out, const fs::path& dir,
                const std::string& more = "") {
    return runPlume("render " + file + more + " --size 32x32 -o " + out + cacheFlag(dir));
}

}  // namespace

TEST(OutputsCli, RenderOverTheParticleFileIsRefusedBeforeAnyWork) {
    const fs::path dir = folder("self");
    const std::string file = particleFile(dir);
    const auto before = fileBytes(file);
    const Result r = renderTo(file, file, dir);
    expectRefused(r, file, file, "-o", before);
    EXPECT_NE(r.err.find("would overwrite the input"), std::string::npos) << r.err;
    EXPECT_EQ(plume::test::countFiles(dir / "cache", ".vdb") +
                  plume::test::countFiles(dir / "cache", ".bin"),
              0u)
        << "nothing baked";
}

TEST(OutputsCli, AHardLinkOrASymlinkToTheFileIsRefused) {
    const fs::path dir = folder("links");
    const std::string file = particleFile(dir);
    const fs::path hard = dir / "hard.png", soft = dir / "soft.png";
    fs::create_hard_link(file, hard);
    fs::create_symlink(file, soft);
    const auto before = fileBytes(file);
    Result r = renderTo(file, hard.string(), dir);
    expectRefused(r, hard.string(), file, "-o", before);
    EXPECT_NE(r.err.find("hard link"), std::string::npos) << r.err;
    r = renderTo(file, soft.string(), dir);
    expectRefused(r, soft.string(), file, "-o", before);
    EXPECT_NE(r.err.find("is a link to"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_symlink(soft));
    // The file through a folder link and a "..": the same file.
    fs::create_directory_symlink(dir, dir / "again");
    const std::string roundabout = (dir / "again" / ".." / dir.filename() / "run.h5part").string();
    r = renderTo(file, roundabout, dir);
    expectRefused(r, roundabout, file, "-o", before);
}

TEST(OutputsCli, ASeriesMemberIsRefused) {
    const fs::path dir = folder("series");
    const fs::path snaps = series(dir, "snap_00", ".hdf5");
    const std::string member = (snaps / "snap_001.hdf5").string();
    const auto before = fileBytes(member);
    Result r = renderTo(snaps.string(), member, dir);
    expectRefused(r, member, member, "-o", before);
    // The movie too (ffmpeg is never started, but must be there: it is looked for first).
    if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "no ffmpeg: the --movie case needs it";
    r = runPlume("render " + snaps.string() + " --size 32x32 --movie " + member + cacheFlag(dir));
    expectRefused(r, member, member, "--movie", before);
}

TEST(OutputsCli, AFrameNamedLikeASeriesMemberIsRefused) {
    // Frames may go into the series' own folder, but no frame may be a member: members named as
    // plume names its frames (step_NNNNNN.png) are refused before the first picture.
    const fs::path dir = folder("frames");
    const fs::path snaps = series(dir, "step_00000", ".png");
    const std::string member = (snaps / "step_000000.png").string();  // the first frame's name
    const auto before = fileBytes(member);
    const Result r = renderTo(snaps.string(), snaps.string(), dir, " --steps 0:1");
    expectRefused(r, member, member, "-o", before);
    EXPECT_EQ(plume::test::countFiles(dir / "cache", ".vdb") +
                  plume::test::countFiles(dir / "cache", ".bin"),
              0u)
        << "nothing baked";
}

TEST(OutputsCli, SaveSceneOverTheFileIsRefusedBeforeItIsWritten) {
    const fs::path dir = folder("scene");
    const std::string file = particleFile(dir);
    const auto before = fileBytes(file);
    const fs::path png = dir / "out.png";
    Result r = renderTo(file, png.string(), dir, " --save-scene " + file);
    expectRefused(r, file, file, "--save-scene", before);
    EXPECT_FALSE(fs::exists(png));
    // The --scene file is an input of every output but --save-scene (which may update it).
    const std::string scene = (dir / "scene.json").string();
    std::ofstream(scene) << "{}\n";
    const auto sceneBefore = fileBytes(scene);
    r = renderTo(file, scene, dir, " --scene " + scene);
    expectRefused(r, scene, scene, "-o", sceneBefore);
}

TEST(OutputsCli, AnOutputInsideTheCacheFolderIsRefused) {
    const fs::path dir = folder("cache");
    const std::string file = particleFile(dir);
    const auto before = fileBytes(file);
    const fs::path cache = dir / "cache";
    const fs::path inside = cache / "picture.png";
    Result r = renderTo(file, inside.string(), dir);
    expectRefused(r, inside.string(), cache.string(), "-o", before, file);
    EXPECT_NE(r.err.find("inside the cache folder"), std::string::npos) << r.err;
    // The cache folder itself as the frames folder.
    r = renderTo(file, cache.string(), dir, " --steps 0:1");
    expectRefused(r, cache.string(), cache.string(), "-o", before, file);
}

TEST(OutputsCli, ViewRefusesAScreenshotOrSceneOverTheFile) {
    // Checked before the window opens, so no display is needed to see the refusal.
    const fs::path dir = folder("view");
    const std::string file = particleFile(dir);
    const auto before = fileBytes(file);
    Result r = runPlume("view " + file + " --frames 1 --screenshot " + file + cacheFlag(dir));
    expectRefused(r, file, file, "--screenshot", before);
    r = runPlume("view " + file + " --frames 1 --save-scene " + file + cacheFlag(dir));
    expectRefused(r, file, file, "--save-scene", before);
    const fs::path link = dir / "shot.png";
    fs::create_hard_link(file, link);
    r = runPlume("view " + file + " --frames 1 --screenshot " + link.string() + cacheFlag(dir));
    expectRefused(r, link.string(), file, "--screenshot", before);
}

TEST(OutputsCli, DemoNeverOverwritesAForeignFile) {
    const fs::path dir = folder("demo");
    const std::string foreign = particleFile(dir, "karman.h5part");  // someone's file, not a demo
    const auto before = fileBytes(foreign);
    Result r = runPlume("demo karman --particles 300 --steps 2 --quiet --out " + dir.string());
    expectRefused(r, dir.string(), foreign, "--out", before);
    EXPECT_NE(r.err.find("not an earlier output of plume demo"), std::string::npos) << r.err;
    // A file of another demo under this name is not ours to replace either.
    fs::remove(foreign);
    ASSERT_EQ(runPlume("demo jet --particles 300 --steps 2 --quiet --out " + dir.string()).rc, 0);
    fs::rename(dir / "jet.h5part", foreign);
    const auto jet = fileBytes(foreign);
    r = runPlume("demo karman --particles 300 --steps 2 --quiet --out " + dir.string());
    expectRefused(r, dir.string(), foreign, "--out", jet);
    // An earlier output of the same demo is replaced.
    fs::remove(foreign);
    ASSERT_EQ(runPlume("demo karman --particles 300 --steps 2 --quiet --out " + dir.string()).rc,
              0);
    r = runPlume("demo karman --particles 400 --steps 2 --quiet --out " + dir.string());
    EXPECT_EQ(r.rc, 0) << r.err;
}

TEST(OutputsCli, AFolderWhereThePngGoesSaysSoBeforeAnyWork) {
    const fs::path dir = folder("etc");
    const std::string file = particleFile(dir);
    const auto before = fileBytes(file);
    const Result r = renderTo(file, "/etc", dir);
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("cannot write the PNG /etc (-o): is a folder"), std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("Success"), std::string::npos) << r.err;
    EXPECT_EQ(plume::test::countFiles(dir / "cache", ".vdb") +
                  plume::test::countFiles(dir / "cache", ".bin"),
              0u)
        << "nothing baked";
    EXPECT_EQ(fileBytes(file), before);
}

TEST(OutputsCli, AMissingFolderGivesTheOsReason) {
    const fs::path dir = folder("missing");
    const std::string file = particleFile(dir);
    const Result r = renderTo(file, "/nonexistent/dir/x.png", dir);
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(
        r.err.find("cannot write the PNG /nonexistent/dir/x.png (-o): No such file or directory"),
        std::string::npos)
        << r.err;
    EXPECT_EQ(plume::test::countFiles(dir / "cache", ".vdb") +
                  plume::test::countFiles(dir / "cache", ".bin"),
              0u)
        << "nothing baked";
}

TEST(OutputsCli, AnUnwritableFolderGivesTheOsReason) {
    // The tests run as root, where permission bits do not stop a write; sysfs refuses new files
    // even to root.
    const fs::path dir = folder("unwritable");
    const std::string file = particleFile(dir);
    {
        std::ofstream probe("/sys/plume-probe.png");
        if (probe) {
            fs::remove("/sys/plume-probe.png");
            GTEST_SKIP() << "/sys accepts new files here: no unwritable folder to try";
        }
    }
    Result r = renderTo(file, "/sys/x.png", dir);
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("cannot write the PNG /sys/x.png (-o): Permission denied"),
              std::string::npos)
        << r.err;
    r = renderTo(file, (dir / "x.png").string(), dir, " --save-scene /sys/s.json");
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(
        r.err.find("cannot write the scene file /sys/s.json (--save-scene): Permission denied"),
        std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.png"));
    r = renderTo(file, "/sys/frames", dir, " --steps 0:1");
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("cannot write the frames folder /sys/frames (-o): Permission denied"),
              std::string::npos)
        << r.err;
}

TEST(OutputsCli, TwoOutputsOfOneCommandNamingOneFileAreRefused) {
    const fs::path dir = folder("collide");
    const std::string file = particleFile(dir);
    const std::string png = (dir / "x.png").string();
    Result r = renderTo(file, png, dir, " --save-scene " + png);
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("the scene file would replace the PNG (-o " + png + ")"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(png)) << "nothing was written";
    fs::create_symlink(png, dir / "alias.json");
    r = runPlume("view " + file + " --screenshot " + png + " --save-scene " +
                 (dir / "alias.json").string() + cacheFlag(dir));
    EXPECT_EQ(r.rc, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("would replace the screenshot"), std::string::npos) << r.err;
}
