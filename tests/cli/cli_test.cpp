// SPDX-License-Identifier: MIT
// End-to-end: the plume binary as a user runs it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "CliRun.h"
#include "TestFiles.h"

using plume::test::data;
using plume::test::Result;
using plume::test::runPlume;
using plume::test::scratch;
using plume::test::slurp;

TEST(Cli, InfoJsonOnTheLammpsRun) {
    const Result r = runPlume("info --json " + data("sim/droplets.h5part"));
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j.size(), 1u);
    const auto& d = j[0];
    EXPECT_EQ(d["layout"], "H5Part");
    EXPECT_EQ(d["steps"], 4);  // tests/data keeps the run's first 4 frames
    EXPECT_EQ(d["identity"], "ids");
    EXPECT_EQ(d["particles"]["min"], 21883);
    EXPECT_EQ(d["stepList"].size(), 4u);
    EXPECT_DOUBLE_EQ(d["stepList"][3]["time"].get<double>(), 27.0);
    EXPECT_TRUE(d["bounds"]["first"].contains("lo"));
    bool vx = false;
    for (const auto& a : d["attributes"]) vx = vx || a["name"] == "vx";
    EXPECT_TRUE(vx);
    EXPECT_TRUE(d["errors"].empty());
}

TEST(Cli, InfoTableAndSeveralFiles) {
    const Result r =
        runPlume("info " + data("real/jet.h5part") + " " + data("real/AGN_subset.h5part"));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("layout       H5Part"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("FLUID_gradRHO"), std::string::npos);
    EXPECT_NE(r.out.find("3 x float32"), std::string::npos);
    EXPECT_NE(r.out.find("AGN_subset"), std::string::npos);
    EXPECT_NE(r.out.find("row index"), std::string::npos);
}

TEST(Cli, InfoOnBadInputFailsWithTheFileNamed) {
    const std::string missing = (scratch() / "missing.h5part").string();
    Result r = runPlume("info " + missing);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;

    const std::string text = (scratch() / "notes.h5").string();
    std::ofstream(text) << "not hdf5";
    r = runPlume("info --json " + text);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.out.find("not an HDF5 file"), std::string::npos) << r.out;

    r = runPlume("info --attribute oops " + text);
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.err.find("plain layout"), std::string::npos) << r.err;
}

TEST(Cli, DemoWritesAReadableSequence) {
    const std::string out = (scratch() / "demo").string();
    Result r = runPlume("demo karman --particles 3000 --steps 5 --quiet --out " + out);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string file = out + "/karman.h5part";
    ASSERT_TRUE(std::filesystem::exists(file)) << r.out;
    r = runPlume("info --json " + file);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["steps"], 5);
    EXPECT_EQ(d["particles"]["min"], 3000);
    EXPECT_EQ(d["particles"]["max"], 3000);
    EXPECT_EQ(d["identity"], "ids");
    ASSERT_TRUE(d["seedVolume"].is_number());
    EXPECT_GT(d["seedVolume"].get<double>(), 0.0);
    bool speed = false, velocity = false;
    for (const auto& a : d["attributes"]) {
        speed = speed || a["name"] == "speed";
        velocity = velocity || (a["name"] == "velocity" && a["components"] == 3);
    }
    EXPECT_TRUE(speed);
    EXPECT_TRUE(velocity);
    EXPECT_EQ(d["properties"]["DemoName"], "karman");
}

TEST(Cli, SyntheticDemoWritesPositionsIdsAndOnRequestVelocity) {
    const std::string out = (scratch() / "synthetic").string();
    Result r = runPlume(
        "demo synthetic --particles 5000 --steps 3 --chunk-rows 1024 --quiet --out " + out);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("GB/s"), std::string::npos) << r.out;
    const std::string file = out + "/synthetic.h5part";
    r = runPlume("info --json " + file);
    ASSERT_EQ(r.rc, 0) << r.err;
    auto d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["steps"], 3);
    EXPECT_EQ(d["particles"]["max"], 5000);
    EXPECT_EQ(d["identity"], "ids");
    EXPECT_EQ(d["attributes"].size(), 0u);  // positions and ids only
    EXPECT_EQ(d["properties"]["DemoName"], "synthetic");
    ASSERT_EQ(
        runPlume("demo synthetic --particles 5000 --steps 3 --velocity --quiet --out " + out).rc,
        0);
    d = nlohmann::json::parse(runPlume("info --json " + file).out)[0];
    ASSERT_EQ(d["attributes"].size(), 1u);
    EXPECT_EQ(d["attributes"][0]["name"], "velocity");
    EXPECT_EQ(d["attributes"][0]["components"], 3);
}

TEST(Cli, DemoIsDeterministicForASeed) {
    const std::string a = (scratch() / "seedA").string(), b = (scratch() / "seedB").string();
    ASSERT_EQ(runPlume("demo jet --particles 500 --steps 3 --seed 7 --quiet --out " + a).rc, 0);
    ASSERT_EQ(runPlume("demo jet --particles 500 --steps 3 --seed 7 --quiet --out " + b).rc, 0);
    const Result da = runPlume("info --json --all-bounds " + a + "/jet.h5part");
    const Result db = runPlume("info --json --all-bounds " + b + "/jet.h5part");
    auto ja = nlohmann::json::parse(da.out)[0], jb = nlohmann::json::parse(db.out)[0];
    EXPECT_EQ(ja["bounds"], jb["bounds"]);
}

TEST(Cli, UnknownDemoListsTheKnownOnes) {
    const Result r = runPlume("demo nonsense --out " + (scratch() / "x").string());
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.err.find("karman"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("dambreak"), std::string::npos) << r.err;
}

TEST(Cli, PlainLayoutFromFlags) {
    const std::string path = (scratch() / "plain.h5").string();
    {
        plume::test::H5Builder b(path);
        std::vector<double> pos(2 * 3 * 3);
        for (std::size_t i = 0; i < pos.size(); ++i) pos[i] = double(i);
        b.doubles("/run/pos", pos, {2, 3, 3});
        b.doubles("/run/time", {0.0, 0.25});
        b.floats("/run/rho", {1, 2, 3, 4, 5, 6}, {2, 3});
    }
    Result r = runPlume(
        "info --json --positions /run/pos --time /run/time --attribute rho=/run/rho " + path);
    ASSERT_EQ(r.rc, 0) << r.err << r.out;
    const auto d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["layout"], "plain");
    EXPECT_EQ(d["steps"], 2);
    EXPECT_DOUBLE_EQ(d["stepList"][1]["time"].get<double>(), 0.25);
    EXPECT_EQ(d["attributes"][0]["name"], "rho");
    EXPECT_DOUBLE_EQ(d["bounds"]["first"]["hi"][2].get<double>(), 8.0);

    r = runPlume("info --json --positions /run/time " + path);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.out.find("expected [T][N][3] or [N][3] positions"), std::string::npos) << r.out;
    // Without the flags the plain layout is not guessed.
    r = runPlume("info " + path);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--positions"), std::string::npos) << r.err;
}

TEST(Cli, InfoShowsOpenPmdSpeciesAndUnits) {
    const std::string file = data("real/openpmd_example.h5");
    Result r = runPlume("info --json " + file);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["layout"], "openPMD");
    EXPECT_EQ(d["particles"]["min"], 128);
    EXPECT_EQ(d["properties"]["species"], "electrons (128)");
    EXPECT_EQ(d["properties"]["position unitSI"], "x 1e-09, y 1e-09, z 1e-09");
    EXPECT_DOUBLE_EQ(d["bounds"]["first"]["lo"][2].get<double>(), 1e-7);  // positionOffset z
    r = runPlume("info --species electrons " + file);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("species read"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("timeUnitSI"), std::string::npos);
    r = runPlume("info --species ions " + file);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no species 'ions' (the file has: electrons)"), std::string::npos)
        << r.err;
}

TEST(Cli, InfoSelectsAnH5mdParticleGroup) {
    const std::string file = data("real/binary_mixture.h5");
    Result r = runPlume("info --json --group B " + file);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["layout"], "H5MD");
    EXPECT_EQ(d["particles"]["max"], 32);
    EXPECT_EQ(d["properties"]["particle groups"], "A (128), B (32)");
    EXPECT_NE(d["properties"]["box"].get<std::string>().find("periodic"), std::string::npos);
    r = runPlume("info " + file);
    EXPECT_NE(r.out.find("particle groups      A (128), B (32)"), std::string::npos) << r.out;
    r = runPlume("info --part-type 1 " + file);
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--part-type selects within PartType files, but this is H5MD"),
              std::string::npos)
        << r.err;
}

TEST(Cli, InfoOnASnapshotSeriesWithPartType) {
    const auto dir = scratch() / "snapshots";
    std::filesystem::create_directories(dir);
    for (int step = 0; step < 2; ++step) {
        plume::test::H5Builder b((dir / ("snap_00" + std::to_string(step) + ".hdf5")).string());
        b.group("/Header");
        b.attributeArray("/Header", "NumPart_ThisFile", {3, 2, 0, 0, 0, 0}, H5T_STD_I32LE);
        b.attributeArray("/Header", "MassTable", {0, 0.5, 0, 0, 0, 0});
        b.attribute("/Header", "Time", 0.5 * (step + 1));
        b.numbers("/PartType0/Coordinates", {1, 2, 3, 4, 5, 6, 7, 8, 9}, {3, 3}, H5T_IEEE_F32LE);
        b.numbers("/PartType0/ParticleIDs", {3, 1, 2}, {}, H5T_STD_U64LE);
        b.numbers("/PartType1/Coordinates", {1, 1, 1, 2, 2, 2}, {2, 3}, H5T_IEEE_F64LE);
        b.numbers("/PartType1/ParticleIDs", {10, 11}, {}, H5T_STD_U64LE);
    }
    Result r = runPlume("info --json --part-type 1 " + dir.string());
    ASSERT_EQ(r.rc, 0) << r.err << r.out;
    auto d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["layout"], "PartType");
    EXPECT_EQ(d["steps"], 2);
    EXPECT_EQ(d["particles"]["max"], 2);
    EXPECT_EQ(d["identity"], "ids");
    EXPECT_EQ(d["properties"]["part types"], "0 gas (3), 1 dark matter (2)");
    EXPECT_EQ(d["stepList"][1]["location"], "snap_001.hdf5:/PartType1");
    EXPECT_DOUBLE_EQ(d["stepList"][1]["time"].get<double>(), 1.0);
    bool masses = false;
    for (const auto& a : d["attributes"]) masses = masses || a["name"] == "Masses";
    EXPECT_TRUE(masses) << "MassTable[1] gives the dark matter a constant mass";
    r = runPlume("info --json '" + (dir / "snap_*.hdf5").string() + "'");
    ASSERT_EQ(r.rc, 0) << r.err;
    d = nlohmann::json::parse(r.out)[0];
    EXPECT_EQ(d["particles"]["max"], 3);  // gas, the first non-empty type
    r = runPlume("info --part-type 7 " + (dir / "snap_000.hdf5").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no part type 7"), std::string::npos) << r.err;
}
