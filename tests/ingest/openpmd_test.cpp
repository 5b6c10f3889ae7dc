// SPDX-License-Identifier: MIT
// openPMD: groupBased and fileBased series, unitSI and positionOffset, constant records,
// species, ids, and the 2.0 draft's variableBased encoding, on files written here.
#include <gtest/gtest.h>

#include <fstream>

#include "TestFiles.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::TempDir;

namespace {

void root(H5Builder& b, const std::string& encoding, const std::string& format = "/data/%T/",
          const std::string& version = "1.1.0") {
    b.stringAttribute("/", "openPMD", version);
    b.attributeArray("/", "openPMDextension", {0}, H5T_STD_U32LE, true);
    b.stringAttribute("/", "basePath", encoding == "variableBased" ? "/data/" : "/data/%T/");
    b.stringAttribute("/", "iterationEncoding", encoding);
    b.stringAttribute("/", "iterationFormat", format);
    b.stringAttribute("/", "particlesPath", "particles/");
    b.stringAttribute("/", "software", "plume tests");
}

void iteration(H5Builder& b, const std::string& group, double time, double timeUnitSI) {
    b.group(group);
    b.attribute(group, "time", time).attribute(group, "dt", 1.0);
    b.attribute(group, "timeUnitSI", timeUnitSI);
}

void component(H5Builder& b, const std::string& path, const std::vector<double>& v, hid_t type,
               double unitSI) {
    b.numbers(path, v, {}, type);
    b.attribute(path, "unitSI", unitSI);
}

void constant(H5Builder& b, const std::string& path, double value, std::size_t n, double unitSI) {
    b.group(path);
    b.attribute(path, "value", value);
    b.attributeArray(path, "shape", {double(n)}, H5T_STD_U64LE);
    b.attribute(path, "unitSI", unitSI);
}

// A species with float32 positions at unitSI 1 and zero constant offsets: x = i, y = 2i, z = -i.
void simpleSpecies(H5Builder& b, const std::string& s, std::size_t n, double base = 0) {
    std::vector<double> x(n), y(n), z(n), id(n);
    for (std::size_t i = 0; i < n; ++i)
        x[i] = base + double(i), y[i] = 2.0 * double(i), z[i] = -double(i), id[i] = 100 + double(i);
    component(b, s + "/position/x", x, H5T_IEEE_F32LE, 1.0);
    component(b, s + "/position/y", y, H5T_IEEE_F32LE, 1.0);
    component(b, s + "/position/z", z, H5T_IEEE_F32LE, 1.0);
    for (const char* c : {"x", "y", "z"}) constant(b, s + "/positionOffset/" + c, 0.0, n, 1.0);
    component(b, s + "/id", id, H5T_STD_U64LE, 1.0);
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

TEST(OpenPmd, UnitSiIntegerOffsetsAndMixedConstantComponents) {
    TempDir dir;
    const std::string path = dir.file("units.h5");
    const double cell = 1e-6;
    {
        H5Builder b(path);
        root(b, "groupBased");
        for (int it : {200, 5}) {  // written out of order: read in numeric order
            const std::string g = "/data/" + std::to_string(it);
            iteration(b, g, 10.0 * it, 1e-15);
            const std::string s = g + "/particles/e";
            // In-cell positions (float32, unitSI = cell) plus integer cell offsets: PIConGPU's way.
            component(b, s + "/position/x", {0.25, 0.5, 0.75}, H5T_IEEE_F32LE, cell);
            constant(b, s + "/position/y", 0.5, 3, cell);
            component(b, s + "/position/z", {1e-7, 2e-7, 3e-7}, H5T_IEEE_F64LE, 1.0);
            component(b, s + "/positionOffset/x", {10, 20, double(it)}, H5T_STD_I32LE, cell);
            constant(b, s + "/positionOffset/y", 7, 3, cell);
            constant(b, s + "/positionOffset/z", 0, 3, 1.0);
            component(b, s + "/id",
                      it == 5 ? std::vector<double>{3, 1, 2} : std::vector<double>{2, 3, 1},
                      H5T_STD_U64LE, 1.0);
            component(b, s + "/momentum/x", {1, 2, 3}, H5T_IEEE_F32LE, 2.0);
            component(b, s + "/momentum/y", {4, 5, 6}, H5T_IEEE_F32LE, 2.0);
            constant(b, s + "/momentum/z", 0.5, 3, 2.0);
            constant(b, s + "/charge", -1.0, 3, 1.602176634e-19);
            component(b, s + "/weighting", {1, 1, 2}, H5T_IEEE_F64LE, 1.0);
        }
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.layout(), "openPMD");
    ASSERT_EQ(ds.stepCount(), 2u);
    EXPECT_EQ(ds.step(0).location, "/data/5/particles/e");
    EXPECT_TRUE(ds.step(1).timeFromFile);
    EXPECT_DOUBLE_EQ(ds.step(1).time, 2000.0 * 1e-15);
    EXPECT_EQ(ds.identity(), Identity::Ids);
    const ParticleStep s = ds.readStep(1, {.allAttributes = true});
    ASSERT_EQ(s.count(), 3u);
    EXPECT_EQ(s.ids, (std::vector<std::int64_t>{2, 3, 1}));
    for (std::size_t i = 0; i < 3; ++i) {
        const double ox[] = {10, 20, 200};
        // Float offsets from the median particle: ~1e-11 m over this 2e-4 m cloud.
        EXPECT_NEAR(s.position(i).x, (0.25 * double(i + 1) + ox[i]) * cell, 1e-10) << i;
        EXPECT_NEAR(s.position(i).y, (0.5 + 7.0) * cell, 1e-15);
        EXPECT_NEAR(s.position(i).z, 1e-7 * double(i + 1), 1e-13);
    }
    const AttributeData* p = s.attribute("momentum");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->components, 3);
    EXPECT_EQ(p->values, (std::vector<float>{2, 8, 1, 4, 10, 1, 6, 12, 1}));
    EXPECT_FLOAT_EQ(s.attribute("charge")->values[2], -1.602176634e-19f);
    EXPECT_EQ(s.attribute("weighting")->values, (std::vector<float>{1, 1, 2}));
    for (const AttributeInfo& a : ds.attributes()) {
        EXPECT_NE(a.name, "id");
        if (a.name == "momentum") {
            EXPECT_EQ(a.sources,
                      (std::vector<std::string>{"momentum/x", "momentum/y", "momentum/z"}));
        }
    }
    EXPECT_EQ(property(ds, "timeUnitSI"), "1e-15");
    EXPECT_NE(property(ds, "positionOffset").find("int32"), std::string::npos);
}

TEST(OpenPmd, Float32AtUnitSiOneIsReadAsStored) {
    TempDir dir;
    const std::string path = dir.file("plain.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        iteration(b, "/data/0", 0, 1);
        simpleSpecies(b, "/data/0/particles/p", 5, 0.1);
    }
    const ParticleStep s = Dataset::open(path).readStep(0);
    ASSERT_EQ(s.count(), 5u);
    EXPECT_EQ(float(s.position(3).x), 3.1f);
    EXPECT_DOUBLE_EQ(s.position(4).z, -4.0);
    EXPECT_EQ(s.ids[4], 104);
}

TEST(OpenPmd, SpeciesAreListedAndSelected) {
    TempDir dir;
    const std::string path = dir.file("species.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        iteration(b, "/data/0", 0, 1);
        simpleSpecies(b, "/data/0/particles/electrons", 4);
        simpleSpecies(b, "/data/0/particles/ions", 2, 50);
        iteration(b, "/data/1", 1, 1);
        simpleSpecies(b, "/data/1/particles/electrons", 4);  // no ions in this iteration
    }
    const Dataset first = Dataset::open(path);
    EXPECT_EQ(first.step(0).count, 4u);
    EXPECT_EQ(property(first, "species"), "electrons (4), ions (2)");
    OpenOptions ions;
    ions.species = "ions";
    const Dataset ds = Dataset::open(path, ions);
    EXPECT_EQ(ds.step(0).count, 2u);
    EXPECT_DOUBLE_EQ(ds.readStep(0).position(1).x, 51.0);
    EXPECT_EQ(ds.step(1).count, 0u);  // absent: an empty step, and the user is told
    EXPECT_FALSE(ds.step(1).problem);
    EXPECT_EQ(ds.readStep(1).count(), 0u);
    EXPECT_TRUE(contains(ds.warnings(), "species 'ions' is absent from /data/1/"));
    EXPECT_EQ(ds.identity(), Identity::Ids);
    ions.species = "positrons";
    try {
        Dataset::open(path, ions);
        FAIL() << "an unknown species must be refused";
    } catch (const IngestError& e) {
        EXPECT_NE(
            std::string(e.what()).find("no species 'positrons' (the file has: electrons, ions)"),
            std::string::npos)
            << e.what();
    }
}

TEST(OpenPmd, TwoDimensionalRunsHaveZAtZero) {
    TempDir dir;
    const std::string path = dir.file("2d.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        iteration(b, "/data/0", 0, 1);
        component(b, "/data/0/particles/e/position/x", {1, 2}, H5T_IEEE_F64LE, 0.5);
        component(b, "/data/0/particles/e/position/y", {3, 4}, H5T_IEEE_F64LE, 0.5);
        constant(b, "/data/0/particles/e/positionOffset/x", 1, 2, 1.0);
        constant(b, "/data/0/particles/e/positionOffset/y", 0, 2, 1.0);
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.identity(), Identity::Index);
    const ParticleStep s = ds.readStep(0);
    EXPECT_DOUBLE_EQ(s.position(1).x, 2.0);
    EXPECT_DOUBLE_EQ(s.position(1).y, 2.0);
    EXPECT_DOUBLE_EQ(s.position(1).z, 0.0);
}

TEST(OpenPmd, FileBasedSeriesFromAFileAFolderOrAPattern) {
    TempDir dir;
    for (int it : {0, 10, 20}) {
        H5Builder b(dir.file("data" + std::to_string(it) + ".h5"));
        root(b, "fileBased", "data%T.h5");
        iteration(b, "/data/" + std::to_string(it), it * 0.5, 2.0);
        simpleSpecies(b, "/data/" + std::to_string(it) + "/particles/e", 3 + std::size_t(it), it);
    }
    std::ofstream(dir.file("notes.txt")) << "not part of the series";
    for (const std::string& given :
         {dir.file("data10.h5"), dir.path().string(), dir.file("data*.h5")}) {
        const Dataset ds = Dataset::open(given);
        ASSERT_EQ(ds.stepCount(), 3u) << given;
        EXPECT_EQ(ds.step(0).location, "data0.h5:/data/0/particles/e") << given;
        EXPECT_EQ(ds.step(2).count, 23u);
        EXPECT_DOUBLE_EQ(ds.step(1).time, 10.0);
        EXPECT_DOUBLE_EQ(ds.readStep(2).position(0).x, 20.0);
        EXPECT_NE(property(ds, "files").find("3 (data0.h5 .. data20.h5)"), std::string::npos);
    }
    // A damaged member is that step's error; the others stay readable.
    std::ofstream(dir.file("data30.h5")) << "truncated";
    const std::string key = Dataset::open(dir.path()).source().key();
    const Dataset ds = Dataset::open(dir.file("data0.h5"));
    ASSERT_EQ(ds.stepCount(), 4u);
    ASSERT_TRUE(ds.step(3).problem);
    EXPECT_NE(ds.step(3).problem->find("not an HDF5 file"), std::string::npos)
        << *ds.step(3).problem;
    try {
        ds.readStep(3);
        FAIL();
    } catch (const IngestError& e) {
        EXPECT_EQ(e.file(), dir.file("data30.h5"));
        EXPECT_EQ(e.step(), std::optional<std::size_t>(3));
    }
    EXPECT_EQ(ds.readStep(1).count(), 13u);
    std::ofstream(dir.file("data30.h5")) << "truncated, and longer";
    EXPECT_NE(Dataset::open(dir.path()).source().key(), key) << "member sizes are in the key";
}

TEST(OpenPmd, PaddedIterationFormat) {
    TempDir dir;
    for (int it : {100, 2}) {
        char name[32];
        std::snprintf(name, sizeof name, "run_%06d.h5", it);
        H5Builder b(dir.file(name));
        root(b, "fileBased", "run_%06T.h5");
        iteration(b, "/data/" + std::to_string(it), it, 1);
        simpleSpecies(b, "/data/" + std::to_string(it) + "/particles/e", 2);
    }
    const Dataset ds = Dataset::open(dir.file("run_000100.h5"));
    ASSERT_EQ(ds.stepCount(), 2u);
    EXPECT_DOUBLE_EQ(ds.step(0).time, 2.0);
    EXPECT_DOUBLE_EQ(ds.step(1).time, 100.0);
}

TEST(OpenPmd, DraftTwoVariableBasedWithoutUnitSi) {
    TempDir dir;
    const std::string path = dir.file("v2.h5");
    {
        H5Builder b(path);
        root(b, "variableBased", "/data/", "2.0.0");
        b.group("/data").attribute("/data", "time", 3.0).attribute("/data", "timeUnitSI", 1.0);
        b.numbers("/data/snapshot", {42}, {1}, H5T_STD_I64LE);
        b.numbers("/data/particles/e/position/x", {1, 2}, {}, H5T_IEEE_F64LE);  // no unitSI: 1
        b.numbers("/data/particles/e/position/y", {1, 2}, {}, H5T_IEEE_F64LE);
        b.numbers("/data/particles/e/position/z", {1, 2}, {}, H5T_IEEE_F64LE);
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 1u);
    EXPECT_DOUBLE_EQ(ds.step(0).time, 3.0);
    EXPECT_DOUBLE_EQ(ds.readStep(0).position(1).y, 2.0);
    EXPECT_FALSE(contains(ds.warnings(), "unitSI")) << "unitSI is optional in 2.0";
    EXPECT_TRUE(contains(ds.warnings(), "no positionOffset"));
}

TEST(OpenPmd, MissingUnitSiIn11IsAssumedOneAndWarned) {
    TempDir dir;
    const std::string path = dir.file("nounit.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        iteration(b, "/data/0", 0, 1);
        for (const char* c : {"x", "y", "z"}) {
            b.numbers(std::string("/data/0/particles/e/position/") + c, {4}, {}, H5T_IEEE_F32LE);
            constant(b, std::string("/data/0/particles/e/positionOffset/") + c, 0, 1, 1);
        }
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_TRUE(contains(ds.warnings(), "has no unitSI (openPMD 1.x requires one): 1 assumed"));
    EXPECT_DOUBLE_EQ(ds.readStep(0).position(0).x, 4.0);
}

TEST(OpenPmd, BadIterationsAreThatStepsErrors) {
    TempDir dir;
    const std::string other = dir.file("other.h5");
    {
        H5Builder b(other);
        b.floats("/x", {1, 2});
    }
    const std::string path = dir.file("bad.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        for (int it = 0; it < 7; ++it) iteration(b, "/data/" + std::to_string(it), it, 1);
        simpleSpecies(b, "/data/0/particles/e", 3);
        component(b, "/data/1/particles/e/momentum/x", {1}, H5T_IEEE_F32LE, 1);  // no position
        simpleSpecies(b, "/data/2/particles/e", 3);
        b.strings("/data/2/particles/e/position/q", {"a", "b", "c"});  // not Cartesian
        b.group("/data/3/particles/e/position");
        b.strings("/data/3/particles/e/position/x", {"a", "b"});
        b.group("/data/4/particles/e/position/x");  // a group without value/shape
        simpleSpecies(b, "/data/5/particles/e", 3);
        component(b, "/data/5/particles/e/positionOffset_extra", {1}, H5T_IEEE_F32LE, 1);
        b.group("/data/6/particles/e/position");
        b.externalLink("/data/6/particles/e/position/x", other, "/x");
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 7u);
    const std::pair<std::size_t, const char*> expected[] = {
        {1, "missing coordinates"},
        {2, "only Cartesian components x, y, z"},
        {3, "holds strings"},
        {4, "is a group where a dataset or a constant record"},
        {6, "external link"}};
    for (const auto& [step, what] : expected) {
        ASSERT_TRUE(ds.step(step).problem) << step;
        EXPECT_NE(ds.step(step).problem->find(what), std::string::npos) << *ds.step(step).problem;
        EXPECT_THROW(ds.readStep(step), IngestError);
    }
    EXPECT_EQ(ds.readStep(0).count(), 3u);
    EXPECT_EQ(ds.readStep(5).count(), 3u);  // the odd record is skipped with a warning
    EXPECT_TRUE(contains(ds.warnings(), "positionOffset_extra"));
}

TEST(OpenPmd, MismatchedLengthsAndFilesThatCannotBeOpened) {
    TempDir dir;
    const std::string path = dir.file("len.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        iteration(b, "/data/0", 0, 1);
        component(b, "/data/0/particles/e/position/x", {1, 2, 3}, H5T_IEEE_F32LE, 1);
        component(b, "/data/0/particles/e/position/y", {1, 2}, H5T_IEEE_F32LE, 1);
        constant(b, "/data/0/particles/e/positionOffset/x", 0, 4, 1);
    }
    const Dataset ds = Dataset::open(path);
    ASSERT_TRUE(ds.step(0).problem);
    EXPECT_NE(ds.step(0).problem->find("mismatched lengths"), std::string::npos);
    EXPECT_THROW(Dataset::open(dir.path()), IngestError) << "groupBased files are not a series";
    const std::string future = dir.file("v3.h5");
    {
        H5Builder b(future);
        root(b, "groupBased", "/data/%T/", "3.0.0");
    }
    try {
        Dataset::open(future);
        FAIL();
    } catch (const IngestError& e) {
        EXPECT_NE(std::string(e.what()).find("openPMD version '3.0.0' is not supported"),
                  std::string::npos);
    }
}

TEST(OpenPmd, ReadCapAppliesBeforeReading) {
    TempDir dir;
    const std::string path = dir.file("cap.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        iteration(b, "/data/0", 0, 1);
        simpleSpecies(b, "/data/0/particles/e", 1000);
    }
    OpenOptions capped;
    capped.maxReadBytes = 1000;
    EXPECT_THROW(Dataset::open(path, capped).readStep(0), IngestError);
}

TEST(OpenPmd, FlippedBytesNeverCrash) {
    TempDir dir;
    const std::string path = dir.file("good.h5");
    {
        H5Builder b(path);
        root(b, "groupBased");
        for (int it : {0, 1}) {
            iteration(b, "/data/" + std::to_string(it), it, 1);
            simpleSpecies(b, "/data/" + std::to_string(it) + "/particles/e", 50);
            constant(b, "/data/" + std::to_string(it) + "/particles/e/charge", -1, 50, 1);
        }
    }
    EXPECT_GT(plume::test::flippedCopiesRefused(path, 90, 10), 0);
}

// Issue 15: position + positionOffset in one pass gives exactly the two-step result
// (position · unitSI, rounded, plus offset · unitSI, rounded), over more than one chunk, for
// PIConGPU's float32 + int32 and for float64 + int64 with other units.
TEST(OpenPmd, FusedScaleAddMatchesTheTwoStepRule) {
    TempDir dir;
    const std::string path = dir.file("fused.h5");
    const std::size_t n = 150000;  // three read chunks
    const double cell = 1e-6, other = 2.5e-7;
    std::vector<double> px(n), ox(n), pz(n), oz(n), id(n);
    for (std::size_t i = 0; i < n; ++i) {
        px[i] = double(float(double(i % 997) / 997.0));  // representable in float32
        ox[i] = double(i % 4096);
        pz[i] = double(i % 313) / 313.0 + 1e-9 * double(i);
        oz[i] = double(i / 7);
        id[i] = double(i);
    }
    {
        H5Builder b(path);
        root(b, "groupBased");
        iteration(b, "/data/0", 0.0, 1.0);
        const std::string s = "/data/0/particles/e";
        component(b, s + "/position/x", px, H5T_IEEE_F32LE, cell);
        component(b, s + "/positionOffset/x", ox, H5T_STD_I32LE, cell);
        constant(b, s + "/position/y", 0.5, n, cell);
        constant(b, s + "/positionOffset/y", 3, n, cell);
        component(b, s + "/position/z", pz, H5T_IEEE_F64LE, 1.0);
        component(b, s + "/positionOffset/z", oz, H5T_STD_I64LE, other);
        component(b, s + "/id", id, H5T_STD_U64LE, 1.0);
    }
    const ParticleStep s = Dataset::open(path).readStep(0);
    ASSERT_EQ(s.count(), n);
    for (std::size_t i = 0; i < n; ++i) {
        double x = px[i] * cell;
        x += ox[i] * cell;
        double z = pz[i] * 1.0;
        z += oz[i] * other;
        ASSERT_EQ(s.offsets[3 * i], static_cast<float>(x - s.origin.x)) << i;
        ASSERT_EQ(s.offsets[3 * i + 2], static_cast<float>(z - s.origin.z)) << i;
    }
}
