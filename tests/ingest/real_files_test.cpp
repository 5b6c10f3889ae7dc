// SPDX-License-Identifier: MIT
// The readers on files written by other programs (../shared/data/real, ../shared/data/sim).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;

namespace {

std::string data(const std::string& rel) {
    const std::string path = std::string(PLUME_SHARED_DATA) + "/" + rel;
    if (!std::filesystem::exists(path)) ADD_FAILURE() << "missing shared test data " << path;
    return path;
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
    const Dataset ds = Dataset::open(data("real/jet.h5part"));
    ASSERT_EQ(ds.stepCount(), 1u);
    EXPECT_EQ(ds.step(0).count, 31065u);
    EXPECT_TRUE(ds.step(0).timeFromFile);  // a 1-element TimeValue array
    const std::vector<AttributeInfo> attrs = ds.attributes();
    const AttributeInfo* grad = find(attrs, "FLUID_gradRHO");
    ASSERT_NE(grad, nullptr);
    EXPECT_EQ(grad->components, 3);
    EXPECT_EQ(grad->sources, (std::vector<std::string>{"FLUID_gradRHO_0", "FLUID_gradRHO_1",
                                                       "FLUID_gradRHO_2"}));
    EXPECT_EQ(find(attrs, "FLUID_gradRHO_0"), nullptr);
    const ParticleStep s = ds.readStep(0, {.attributes = {"FLUID_gradRHO", "FLUID_density"}});
    EXPECT_EQ(s.attribute("FLUID_gradRHO")->values.size(), 3 * s.count());
}

TEST(RealFiles, LammpsDropletsMatchTheRawHdf5Values) {
    const std::string path = data("sim/droplets.h5part");
    const Dataset ds = Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 26u);
    EXPECT_EQ(ds.identity(), Identity::Ids);
    for (std::size_t i = 0; i < ds.stepCount(); ++i) {
        EXPECT_EQ(ds.step(i).count, 21883u);
        EXPECT_NEAR(ds.step(i).time, 9.0 * double(i), 1e-6) << i;
    }
    const ParticleStep s = ds.readStep(20, {.attributes = {"vx", "ke"}});
    ASSERT_EQ(s.count(), 21883u);

    // Independent read of the same datasets through the raw C API.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    std::vector<float> x(21883), vx(21883);
    std::vector<long long> id(21883);
    const std::string group = ds.step(20).location;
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

TEST(RealFiles, OtherLayoutsAreRefusedCleanlyUntilTheirReadersExist) {
    // openPMD, H5MD: a clear "no layout" error naming the file, never a crash. (Their
    // readers come with the next issue; this test then moves to their own tests.)
    for (const char* f : {"real/binary_mixture.h5", "real/openpmd_example.h5",
                          "real/first_five.h5md", "sim/droplets.h5md"}) {
        try {
            Dataset::open(data(f));
            ADD_FAILURE() << f << " opened";
        } catch (const IngestError& e) {
            EXPECT_NE(std::string(e.what()).find("no particle layout recognised"), std::string::npos)
                << e.what();
        }
    }
}
