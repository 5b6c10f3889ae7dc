// SPDX-License-Identifier: MIT
// GADGET/SWIFT PartType snapshots: series from a file, a folder or a pattern, identity by
// reshuffled ParticleIDs, part types, Header attributes, float32/float64, chunked gzip, and
// damaged or inconsistent members, written here.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>

#include "TestFiles.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::Storage;
using plume::test::TempDir;

namespace {

// Particle with id k sits at (k, 2k, step); rows are shuffled differently in every step.
struct Snap {
    double time = 0;
    std::vector<std::int64_t> ids;  // gas (PartType0) ids, in file order
    std::size_t darkMatter = 0;     // PartType1, with positions only
    bool float32 = true;
    std::vector<double> massTable = {0, 0.5, 0, 0, 0, 0};
};

void writeSnap(const std::string& path, std::size_t step, const Snap& s) {
    H5Builder b(path);
    const double n0 = double(s.ids.size()), n1 = double(s.darkMatter);
    b.group("/Header");
    b.attributeArray("/Header", "NumPart_ThisFile", {n0, n1, 0, 0, 0, 0}, H5T_STD_I32LE);
    b.attributeArray("/Header", "NumPart_Total", {n0, n1, 0, 0, 0, 0}, H5T_STD_U32LE);
    b.attributeArray("/Header", "NumPart_Total_HighWord", {0, 0, 0, 0, 0, 0}, H5T_STD_U32LE);
    b.attributeArray("/Header", "MassTable", s.massTable);
    b.attribute("/Header", "Time", s.time).attribute("/Header", "Redshift", 1.0 / s.time - 1);
    b.attribute("/Header", "BoxSize", 100.0);
    b.attributeArray("/Header", "NumFilesPerSnapshot", {1}, H5T_STD_I32LE, true);
    b.group("/Units").attribute("/Units", "Unit length in cgs (U_L)", 3.08567758e24);
    const hid_t type = s.float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
    const Storage gz{{16, 3}, 4, true, {}};
    if (!s.ids.empty()) {
        std::vector<double> xyz, ids, u;
        for (std::int64_t k : s.ids) {
            xyz.insert(xyz.end(), {double(k), 2.0 * double(k), double(step)});
            ids.push_back(double(k));
            u.push_back(10.0 * double(k));
        }
        b.numbers("/PartType0/Coordinates", xyz, {s.ids.size(), 3}, type, gz);
        b.numbers("/PartType0/ParticleIDs", ids, {}, H5T_STD_U64LE, {{16}, 4, false, {}});
        b.numbers("/PartType0/InternalEnergy", u, {}, H5T_IEEE_F32LE);
        b.numbers("/PartType0/Velocities", std::vector<double>(3 * s.ids.size(), 1.5),
                  {s.ids.size(), 3}, H5T_IEEE_F32LE);
        b.numbers("/PartType0/Masses", std::vector<double>(s.ids.size(), 0.25), {}, H5T_IEEE_F64LE);
    }
    if (s.darkMatter) {
        std::vector<double> xyz(3 * s.darkMatter, 7.0), ids(s.darkMatter);
        for (std::size_t i = 0; i < s.darkMatter; ++i) ids[i] = 1000.0 + double(i);
        b.numbers("/PartType1/Coordinates", xyz, {s.darkMatter, 3}, H5T_IEEE_F64LE);
        b.numbers("/PartType1/ParticleIDs", ids, {}, H5T_STD_U32LE);
    }
}

// Three snapshots of 200 gas particles, ids 0..199 shuffled per step, and 10 dark matter.
void writeSeries(const TempDir& dir) {
    std::vector<std::int64_t> ids(200);
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::int64_t(i);
    for (std::size_t step = 0; step < 3; ++step) {
        std::rotate(ids.begin(), ids.begin() + 37, ids.end());
        std::reverse(ids.begin() + std::ptrdiff_t(step * 11), ids.end());
        char name[32];
        std::snprintf(name, sizeof name, "snap_%03zu.hdf5", step);
        writeSnap(dir.file(name), step, {0.25 * double(step + 1), ids, 10, step != 1});
    }
}

bool contains(const std::vector<std::string>& lines, const std::string& what) {
    for (const std::string& l : lines)
        if (l.find(what) != std::string::npos) return true;
    return false;
}

std::string property(const Dataset& ds, const std::string& key) {
    for (const auto& [k, v] : ds.properties())
        if (k == key) return v;
    return "";
}

}  // namespace

TEST(PartType, SeriesFromTheFirstFileAFolderOrAPattern) {
    TempDir dir;
    writeSeries(dir);
    std::ofstream(dir.file("README")) << "notes";
    for (const std::string& given :
         {dir.file("snap_000.hdf5"), dir.path().string(), dir.file("snap_*.hdf5")}) {
        const Dataset ds = Dataset::open(given);
        EXPECT_EQ(ds.layout(), "PartType");
        ASSERT_EQ(ds.stepCount(), 3u) << given;
        EXPECT_EQ(ds.step(1).location, "snap_001.hdf5:/PartType0");
        EXPECT_DOUBLE_EQ(ds.step(2).time, 0.75);
        EXPECT_TRUE(ds.step(2).timeFromFile);
        EXPECT_EQ(ds.step(0).count, 200u);
        EXPECT_EQ(ds.identity(), Identity::Ids);
    }
}

TEST(PartType, ReshuffledIdsGiveIdentityInFloat32AndFloat64Steps) {
    TempDir dir;
    writeSeries(dir);
    const Dataset ds = Dataset::open(dir.file("snap_000.hdf5"));
    for (std::size_t step = 0; step < 3; ++step) {  // step 1 is float64, the others float32
        const ParticleStep s = ds.readStep(step, {.attributes = {"InternalEnergy", "Velocities"}});
        ASSERT_EQ(s.count(), 200u);
        std::map<std::int64_t, std::size_t> row;
        for (std::size_t i = 0; i < s.count(); ++i) row[s.ids[i]] = i;
        ASSERT_EQ(row.size(), 200u);
        for (std::int64_t k : {0, 57, 199}) {
            const std::size_t i = row.at(k);
            EXPECT_DOUBLE_EQ(s.position(i).x, double(k)) << step;
            EXPECT_DOUBLE_EQ(s.position(i).y, 2.0 * double(k));
            EXPECT_DOUBLE_EQ(s.position(i).z, double(step));
            EXPECT_EQ(s.attribute("InternalEnergy")->values[i], 10.0f * float(k));
        }
        EXPECT_EQ(s.attribute("Velocities")->components, 3);
    }
    EXPECT_NE(ds.readStep(0).ids, ds.readStep(1).ids) << "rows are reshuffled";
}

TEST(PartType, PartTypesHeaderAndConstantMasses) {
    TempDir dir;
    writeSeries(dir);
    const Dataset gas = Dataset::open(dir.file("snap_001.hdf5"));
    EXPECT_EQ(gas.stepCount(), 3u) << "any member opens the whole series";
    EXPECT_EQ(property(gas, "part types"), "0 gas (200), 1 dark matter (10)");
    EXPECT_EQ(property(gas, "BoxSize"), "100");
    EXPECT_EQ(property(gas, "MassTable"), "0, 0.5, 0, 0, 0, 0");
    EXPECT_NE(property(gas, "units").find("Unit length in cgs (U_L) 3.08567758e+24"),
              std::string::npos);
    OpenOptions dm;
    dm.partType = 1;
    const Dataset ds = Dataset::open(dir.path(), dm);
    EXPECT_EQ(ds.step(0).count, 10u);
    const ParticleStep s = ds.readStep(0, {.allAttributes = true});
    EXPECT_EQ(s.ids[3], 1003);
    EXPECT_DOUBLE_EQ(s.position(9).z, 7.0);
    ASSERT_NE(s.attribute("Masses"), nullptr);  // from MassTable[1]
    EXPECT_EQ(s.attribute("Masses")->values, std::vector<float>(10, 0.5f));
    dm.partType = 4;  // stars: none yet, an empty step each
    const Dataset stars = Dataset::open(dir.path(), dm);
    EXPECT_EQ(stars.step(0).count, 0u);
    EXPECT_FALSE(stars.step(0).problem);
    EXPECT_EQ(stars.readStep(2).count(), 0u);
    dm.partType = 9;
    try {
        Dataset::open(dir.path(), dm);
        FAIL();
    } catch (const IngestError& e) {
        EXPECT_NE(std::string(e.what()).find("no part type 9 (types 0..5"), std::string::npos)
            << e.what();
    }
}

TEST(PartType, DefaultIsTheFirstNonEmptyType) {
    TempDir dir;
    writeSnap(dir.file("dmo.hdf5"), 0, {1.0, {}, 4, true});
    const Dataset ds = Dataset::open(dir.file("dmo.hdf5"));
    EXPECT_EQ(ds.stepCount(), 1u) << "a name without a series is one step";
    EXPECT_EQ(ds.step(0).location, "dmo.hdf5:/PartType1");
    EXPECT_EQ(ds.step(0).count, 4u);
}

TEST(PartType, DamagedMissingAndInconsistentMembersAreTheirStepsErrors) {
    TempDir dir;
    writeSeries(dir);
    std::ofstream(dir.file("snap_003.hdf5")) << "not hdf5";
    const auto bytes = plume::test::fileBytes(dir.file("snap_002.hdf5"));
    std::ofstream(dir.file("snap_004.hdf5"), std::ios::binary).write(bytes.data(), 4000);
    std::filesystem::create_symlink(dir.file("gone.hdf5"), dir.file("snap_005.hdf5"));
    {
        H5Builder b(dir.file("snap_006.hdf5"));
        b.group("/Header");
        b.attributeArray("/Header", "NumPart_ThisFile", {5, 0, 0, 0, 0, 0}, H5T_STD_I32LE);
        b.doubles("/PartType0/Coordinates", {1, 2, 3}, {1, 3});
    }
    {
        H5Builder b(dir.file("snap_007.hdf5"));
        b.group("/Header");
        b.attributeArray("/Header", "NumFilesPerSnapshot", {4}, H5T_STD_I32LE, true);
        b.doubles("/PartType0/Coordinates", {1, 2, 3}, {1, 3});
    }
    {
        H5Builder b(dir.file("snap_008.hdf5"));
        b.group("/Header").group("/PartType0");
        b.strings("/PartType0/Coordinates", {"x", "y"});
    }
    const Dataset ds = Dataset::open(dir.file("snap_000.hdf5"));
    ASSERT_EQ(ds.stepCount(), 9u);
    const std::pair<std::size_t, const char*> expected[] = {
        {3, "not an HDF5 file"},   {4, "HDF5"},
        {5, "no such file"},       {6, "mismatched lengths"},
        {7, "split over 4 files"}, {8, "holds strings"}};
    for (const auto& [step, what] : expected) {
        ASSERT_TRUE(ds.step(step).problem) << step;
        EXPECT_NE(ds.step(step).problem->find(what), std::string::npos) << *ds.step(step).problem;
        try {
            ds.readStep(step);
            ADD_FAILURE() << step;
        } catch (const IngestError& e) {
            EXPECT_NE(e.file().find("snap_00" + std::to_string(step)), std::string::npos)
                << e.what();
        }
    }
    EXPECT_EQ(ds.readStep(2).count(), 200u);
    EXPECT_TRUE(contains(ds.warnings(), "cannot be read"));
}

TEST(PartType, NoParticleIdsFallsBackToRowsWithAWarning) {
    TempDir dir;
    {
        H5Builder b(dir.file("noid.hdf5"));
        b.group("/Header");
        b.attributeArray("/Header", "NumPart_ThisFile", {2, 0, 0, 0, 0, 0}, H5T_STD_I32LE);
        b.doubles("/PartType0/Coordinates", {1, 2, 3, 4, 5, 6}, {2, 3});
    }
    const Dataset ds = Dataset::open(dir.file("noid.hdf5"));
    EXPECT_EQ(ds.identity(), Identity::Index);
    EXPECT_TRUE(contains(ds.warnings(), "snapshots reorder particles every step"));
    EXPECT_TRUE(contains(ds.warnings(), "no Header/Time"));
    EXPECT_DOUBLE_EQ(ds.readStep(0).position(1).z, 6.0);
}

TEST(PartType, FoldersOfSingleFileLayoutsAreRefusedClearly) {
    TempDir dir;
    {
        H5Builder b(dir.file("run.h5part"));
        plume::test::addH5PartStep(b, "/Step#0", {1, 2, 3}, 0);
    }
    try {
        Dataset::open(dir.path());
        FAIL();
    } catch (const IngestError& e) {
        EXPECT_NE(std::string(e.what()).find("is H5Part, which keeps all steps in one file"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(Dataset::open(dir.file("nothing_*.hdf5")), IngestError);
}

TEST(PartType, FlippedBytesNeverCrash) {
    TempDir dir;
    std::vector<std::int64_t> ids(60);
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::int64_t(59 - i);
    writeSnap(dir.file("good.hdf5"), 0, {0.5, ids, 5, true});
    EXPECT_GT(plume::test::flippedCopiesRefused(dir.file("good.hdf5"), 90, 25), 0);
}
