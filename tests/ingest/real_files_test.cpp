// SPDX-License-Identifier: MIT
// The readers on files written by other programs (tests/data/real, tests/data/sim).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;

namespace {

std::string data(const std::string& rel) {
    const std::string path = std::string(PLUME_TEST_DATA) + "/" + rel;
    if (!std::filesystem::exists(path)) ADD_FAILURE() << "missing test data (tests/data) " << path;
    return path;
}

// Reads `count` values from `start` of a dataset through the raw C API, as doubles.
std::vector<double> raw(const std::string& file, const std::string& dataset,
                        std::vector<hsize_t> start = {}, std::vector<hsize_t> count = {}) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    if (count.empty()) {
        count.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
        H5Sget_simple_extent_dims(space, count.data(), nullptr);
        start.assign(count.size(), 0);
    }
    hsize_t n = 1;
    for (hsize_t c : count) n *= c;
    std::vector<double> out(n);
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    const hid_t mem = H5Screate_simple(1, &n, nullptr);
    if (f < 0 || d < 0 || H5Dread(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, out.data()) < 0)
        ADD_FAILURE() << "raw read of " << file << ":" << dataset << " failed";
    H5Sclose(mem), H5Sclose(space), H5Dclose(d), H5Fclose(f);
    return out;
}

// A numeric attribute through the raw C API.
double rawAttribute(const std::string& file, const std::string& object, const char* name) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t a = H5Aopen_by_name(f, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
    double v = std::nan("");
    if (a < 0 || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) ADD_FAILURE() << object << "@" << name;
    H5Aclose(a), H5Fclose(f);
    return v;
}

const AttributeInfo* find(const std::vector<AttributeInfo>& attrs, const std::string& name) {
    for (const AttributeInfo& a : attrs)
        if (a.name == name) return &a;
    return nullptr;
}

}  // namespace

TEST(RealFiles, AgnSubsetFromPvMeshless) {
    const Dataset ds = Dataset::open(data("real/AGN_subset.h5part"));
    EXPECT_EQ(ds.layout(), "H5Part");
    ASSERT_EQ(ds.stepCount(), 1u);
    EXPECT_EQ(ds.step(0).count, 11496u);
    EXPECT_EQ(ds.identity(), Identity::Index);
    const std::vector<AttributeInfo> attrs = ds.attributes();
    ASSERT_NE(find(attrs, "mass"), nullptr);
    EXPECT_EQ(find(attrs, "mass")->type, ScalarType::Float64);
    ASSERT_NE(find(attrs, "HOP"), nullptr);
    const ParticleStep s = ds.readStep(0, {.allAttributes = true});
    EXPECT_EQ(s.count() + s.droppedNonFinite, 11496u);
    EXPECT_FALSE(s.problem());
    EXPECT_FALSE(s.bounds.empty());
    EXPECT_EQ(s.attributes.size(), attrs.size());
}

TEST(RealFiles, JetFromPvMeshlessJoinsVectorParts) {
    // The first 10,000 of its 31,065 particles (tests/data/README.md: how it was cut).
    const Dataset ds = Dataset::open(data("real/jet.h5part"));
    ASSERT_EQ(ds.stepCount(), 1u);
    EXPECT_EQ(ds.step(0).count, 10000u);
    EXPECT_TRUE(ds.step(0).timeFromFile);  // a 1-element TimeValue array
    const std::vector<AttributeInfo> attrs = ds.attributes();
    const AttributeInfo* grad = find(attrs, "FLUID_gradRHO");
    ASSERT_NE(grad, nullptr);
    EXPECT_EQ(grad->components, 3);
    EXPECT_EQ(grad->sources,
              (std::vector<std::string>{"FLUID_gradRHO_0", "FLUID_gradRHO_1", "FLUID_gradRHO_2"}));
    EXPECT_EQ(find(attrs, "FLUID_gradRHO_0"), nullptr);
    const ParticleStep s = ds.readStep(0, {.attributes = {"FLUID_gradRHO", "FLUID_density"}});
    EXPECT_EQ(s.attribute("FLUID_gradRHO")->values.size(), 3 * s.count());
}

TEST(RealFiles, LammpsDropletsMatchTheRawHdf5Values) {
    // The run's first 4 of 26 frames (tests/data/README.md): t = 0, 9, 18, 27.
    const std::string path = data("sim/droplets.h5part");
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 4u);
    EXPECT_EQ(rawAttribute(path, "/", "NumSteps"), 4.0);
    EXPECT_EQ(ds.identity(), Identity::Ids);
    for (std::size_t i = 0; i < ds.stepCount(); ++i) {
        EXPECT_EQ(ds.step(i).count, 21883u);
        EXPECT_NEAR(ds.step(i).time, 9.0 * double(i), 1e-6) << i;
    }
    const ParticleStep s = ds.readStep(3, {.attributes = {"vx", "ke"}});
    ASSERT_EQ(s.count(), 21883u);

    // Independent read of the same datasets through the raw C API.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    std::vector<float> x(21883), vx(21883);
    std::vector<long long> id(21883);
    const std::string group = ds.step(3).location;
    hid_t d = H5Dopen2(f, (group + "/x").c_str(), H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
    H5Dclose(d);
    d = H5Dopen2(f, (group + "/vx").c_str(), H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, vx.data());
    H5Dclose(d);
    d = H5Dopen2(f, (group + "/id").c_str(), H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, id.data());
    H5Dclose(d);
    H5Fclose(f);
    for (std::size_t i = 0; i < x.size(); i += 97) {
        EXPECT_NEAR(s.position(i).x, double(x[i]), 1e-5 * (1 + std::abs(x[i])));
        EXPECT_EQ(s.attribute("vx")->values[i], vx[i]);
        EXPECT_EQ(s.ids[i], id[i]);
    }
}

TEST(RealFiles, EveryRealFileOpensOrIsRefusedWithTheReason) {
    // What each file is read as; anything else in the folder (licences) must be refused.
    const std::map<std::string, std::string> layouts = {
        {"AGN_subset.h5part", "H5Part"},
        {"jet.h5part", "H5Part"},
        {"binary_mixture.h5", "H5MD"},
        {"timedependent_box.h5", "H5MD"},
        {"full_vmd_structure.h5", "H5MD"},
        {"full_vmd_structure_id.h5", "H5MD"},
        {"full_vmd_structure_image.h5", "H5MD"},
        {"half_complete_vmd_structure.h5", "H5MD"},
        {"no_vmd_structure.h5", "H5MD"},
        {"no_vmd_structure_different_times.h5", "H5MD"},
        {"first_five.h5md", "H5MD"},
        {"openpmd_example.h5", "openPMD"}};
    std::vector<std::string> files = {data("sim/droplets.h5md")};
    for (const auto& e : std::filesystem::directory_iterator(data("real")))
        files.push_back(e.path().string());
    std::size_t opened = 0;
    for (const std::string& f : files) {
        const std::string name = std::filesystem::path(f).filename().string();
        const auto expected = name == "droplets.h5md" ? std::string("H5MD")
                              : layouts.count(name)   ? layouts.at(name)
                                                      : std::string();
        try {
            const Dataset ds = Dataset::open(f);
            EXPECT_EQ(ds.layout(), expected) << f;
            for (std::size_t i = 0; i < ds.stepCount(); ++i) {
                EXPECT_FALSE(ds.step(i).problem) << f << " step " << i;
                EXPECT_FALSE(ds.readStep(i, {.allAttributes = true}).problem()) << f << " " << i;
            }
            ++opened;
        } catch (const IngestError& e) {
            EXPECT_TRUE(expected.empty()) << f << " refused: " << e.what();
            EXPECT_EQ(e.file(), f);
            EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos)
                << e.what();
        }
    }
    EXPECT_EQ(opened, layouts.size() + 1);
}

TEST(RealFiles, OpenPmdExampleMatchesTheRawValuesInSi) {
    const std::string path = data("real/openpmd_example.h5");
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 1u);
    const std::string s = "/data/0/particles/electrons";
    EXPECT_EQ(ds.step(0).location, s);
    EXPECT_DOUBLE_EQ(ds.step(0).time, rawAttribute(path, "/data/0", "time") *
                                          rawAttribute(path, "/data/0", "timeUnitSI"));
    const ParticleStep p = ds.readStep(0, {.allAttributes = true});
    ASSERT_EQ(p.count(), 128u);
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
        const std::vector<double> x = raw(path, s + "/position/" + axes[a]);
        const double unit = rawAttribute(path, s + "/position/" + axes[a], "unitSI");
        const std::string off = s + "/positionOffset/" + axes[a];
        const double offset = rawAttribute(path, off, "value") * rawAttribute(path, off, "unitSI");
        for (std::size_t i = 0; i < 128; i += 9)
            EXPECT_NEAR(p.position(i)[a], x[i] * unit + offset, 1e-18) << axes[a] << i;
    }
    EXPECT_NEAR(p.position(0).z, 1e-7, 1e-18);  // the constant positionOffset z = 100 nm
    const float charge = float(rawAttribute(path, s + "/charge", "value") *
                               rawAttribute(path, s + "/charge", "unitSI"));
    EXPECT_EQ(p.attribute("charge")->values[5], charge);
    EXPECT_EQ(p.attribute("momentum")->components, 3);
    EXPECT_EQ(ds.identity(), Identity::Index);  // the example has no id record
}

TEST(RealFiles, HalmdGzipFloat32GroupsMatchTheRawValues) {
    const std::string path = data("real/binary_mixture.h5");
    OpenOptions b;
    b.group = "B";
    const Dataset ds = Dataset::open(path, b);
    ASSERT_EQ(ds.stepCount(), 2u);
    const std::vector<double> time = raw(path, "/particles/B/position/time");
    EXPECT_DOUBLE_EQ(ds.step(1).time, time[1]);
    const ParticleStep s = ds.readStep(1, {.attributes = {"velocity", "mass"}});
    ASSERT_EQ(s.count(), 32u);
    const std::vector<double> x = raw(path, "/particles/B/position/value", {1, 0, 0}, {1, 32, 3});
    const std::vector<double> v = raw(path, "/particles/B/velocity/value", {1, 0, 0}, {1, 32, 3});
    for (std::size_t i = 0; i < 32; ++i)
        for (int c = 0; c < 3; ++c) {
            const double expect = x[3 * i + std::size_t(c)];
            EXPECT_NEAR(s.position(i)[c], expect, 1e-6 * (1 + std::abs(expect)));
            EXPECT_EQ(s.attribute("velocity")->values[3 * i + std::size_t(c)],
                      float(v[3 * i + std::size_t(c)]));
        }
    EXPECT_EQ(Dataset::open(path).step(0).count, 128u);  // group A by default
}

TEST(RealFiles, VmdImagesUnwrapAndIdsAreRead) {
    const std::string path = data("real/full_vmd_structure_image.h5");
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 21u);
    const std::vector<double> edges = raw(path, "/particles/atoms/box/edges");
    for (std::size_t t : {std::size_t(1), std::size_t(20)}) {
        const ParticleStep s = ds.readStep(t);
        const auto x = raw(path, "/particles/atoms/position/value", {t, 0, 0}, {1, 100, 3});
        const auto n = raw(path, "/particles/atoms/image/value", {t, 0, 0}, {1, 100, 3});
        for (std::size_t i = 0; i < 100; ++i)
            for (std::size_t c = 0; c < 3; ++c) {
                double expect = x[3 * i + c];
                for (std::size_t k = 0; k < 3; ++k) expect += n[3 * i + k] * edges[3 * k + c];
                EXPECT_NEAR(s.position(i)[int(c)], expect, 1e-5) << t << " " << i;
            }
    }
    const std::string withIds = data("real/full_vmd_structure_id.h5");
    const Dataset ids = Dataset::open(withIds);
    EXPECT_EQ(ids.identity(), Identity::Ids);
    const std::vector<double> id0 = raw(withIds, "/particles/atoms/id/value", {0, 0}, {1, 100});
    const ParticleStep s = ids.readStep(0);
    for (std::size_t i = 0; i < 100; ++i) EXPECT_EQ(s.ids[i], std::int64_t(id0[i]));
    EXPECT_EQ(s.ids[0], 1);  // the file swaps the first two ids in its first frames
}

TEST(RealFiles, H5mdQuirks) {
    // MDAnalysis: step has 1 entry for 3 frames of value, so 1 frame is read, with a warning.
    const Dataset mda = Dataset::open(data("real/first_five.h5md"));
    EXPECT_EQ(mda.stepCount(), 1u);
    EXPECT_FALSE(mda.warnings().empty());
    // Groups with different frame counts and types; a time-dependent box.
    OpenOptions atoms1;
    atoms1.group = "atoms1";
    const Dataset other = Dataset::open(data("real/no_vmd_structure_different_times.h5"), atoms1);
    EXPECT_EQ(other.stepCount(), 20u);
    EXPECT_EQ(Dataset::open(data("real/timedependent_box.h5")).stepCount(), 2u);
    // No /h5md, no step, no time: read, with the index standing in.
    const Dataset half = Dataset::open(data("real/half_complete_vmd_structure.h5"));
    EXPECT_EQ(half.stepCount(), 100u);
    EXPECT_EQ(half.step(0).count, 124u);
    EXPECT_FALSE(half.step(5).timeFromFile);
}

TEST(RealFiles, LammpsDropletsReadTheSameAsH5mdAndH5Part) {
    const Dataset md = Dataset::open(data("sim/droplets.h5md"));
    const Dataset part = Dataset::open(data("sim/droplets.h5part"));
    ASSERT_EQ(md.stepCount(), part.stepCount());
    EXPECT_EQ(md.identity(), Identity::Ids);
    for (std::size_t t = 0; t < md.stepCount(); ++t) {
        EXPECT_DOUBLE_EQ(md.step(t).time, part.step(t).time);
        const ParticleStep a = md.readStep(t, {.attributes = {"velocity", "kinetic_energy"}});
        const ParticleStep b = part.readStep(t, {.attributes = {"vx", "vz", "ke"}});
        ASSERT_EQ(a.count(), b.count()) << t;
        std::map<std::int64_t, std::size_t> row;
        for (std::size_t i = 0; i < b.count(); ++i) row[b.ids[i]] = i;
        for (std::size_t i = 0; i < a.count(); ++i) {
            const std::size_t j = row.at(a.ids[i]);
            ASSERT_EQ(a.position(i), b.position(j)) << "step " << t << " id " << a.ids[i];
            ASSERT_EQ(a.attribute("velocity")->values[3 * i], b.attribute("vx")->values[j]);
            ASSERT_EQ(a.attribute("velocity")->values[3 * i + 2], b.attribute("vz")->values[j]);
            ASSERT_EQ(a.attribute("kinetic_energy")->values[i], b.attribute("ke")->values[j]);
        }
    }
}
