// SPDX-License-Identifier: MIT
#include "TestFiles.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <fstream>
#include <random>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"
#include "plume/ingest/H5PartWriter.h"

namespace plume::test {

TempDir::TempDir() {
    static std::atomic<int> counter{0};
    mPath = std::filesystem::temp_directory_path() /
            ("plume-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(mPath);
    std::filesystem::create_directories(mPath);
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(mPath, ec);
}

H5Builder::H5Builder(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    mFile = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (mFile < 0) ADD_FAILURE() << "cannot create " << path;
}

H5Builder::~H5Builder() {
    close();
}

void H5Builder::close() {
    if (mFile >= 0) H5Fclose(mFile);
    mFile = -1;
}

H5Builder& H5Builder::group(const std::string& path) {
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t g = H5Gcreate2(mFile, path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) ADD_FAILURE() << "cannot create group " << path;
    H5Gclose(g);
    H5Pclose(lcpl);
    return *this;
}

namespace {
template <class T>
void writeDataset(hid_t file, const std::string& path, hid_t fileType, hid_t memType,
                  const std::vector<T>& data, std::vector<hsize_t> dims) {
    if (dims.empty()) dims = {data.size()};
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t ds = H5Dcreate2(file, path.c_str(), fileType, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    if (ds < 0) ADD_FAILURE() << "cannot create dataset " << path;
    if (!data.empty() && H5Dwrite(ds, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
        ADD_FAILURE() << "cannot write dataset " << path;
    H5Dclose(ds);
    H5Sclose(space);
    H5Pclose(lcpl);
}
}  // namespace

H5Builder& H5Builder::floats(const std::string& path, const std::vector<float>& data,
                             std::vector<hsize_t> dims) {
    writeDataset(mFile, path, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, data, std::move(dims));
    return *this;
}

H5Builder& H5Builder::doubles(const std::string& path, const std::vector<double>& data,
                              std::vector<hsize_t> dims) {
    writeDataset(mFile, path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, std::move(dims));
    return *this;
}

H5Builder& H5Builder::int64s(const std::string& path, const std::vector<std::int64_t>& data,
                             std::vector<hsize_t> dims) {
    writeDataset(mFile, path, H5T_STD_I64LE, H5T_NATIVE_INT64, data, std::move(dims));
    return *this;
}

H5Builder& H5Builder::strings(const std::string& path, const std::vector<std::string>& data) {
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 16);
    std::vector<char> buf(16 * data.size(), '\0');
    for (std::size_t i = 0; i < data.size(); ++i) data[i].copy(&buf[16 * i], 15);
    hsize_t dims = data.size();
    hid_t space = H5Screate_simple(1, &dims, nullptr);
    hid_t ds = H5Dcreate2(mFile, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
    H5Dclose(ds);
    H5Sclose(space);
    H5Tclose(type);
    return *this;
}

H5Builder& H5Builder::numbers(const std::string& path, const std::vector<double>& data,
                              std::vector<hsize_t> dims, hid_t fileType, const Storage& storage) {
    if (dims.empty()) dims = {data.size()};
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (!storage.chunk.empty()) {
        H5Pset_chunk(dcpl, static_cast<int>(storage.chunk.size()), storage.chunk.data());
        if (storage.shuffle) H5Pset_shuffle(dcpl);
        if (storage.gzip > 0) H5Pset_deflate(dcpl, static_cast<unsigned>(storage.gzip));
    }
    if (storage.fill) H5Pset_fill_value(dcpl, H5T_NATIVE_DOUBLE, &*storage.fill);
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t ds = H5Dcreate2(mFile, path.c_str(), fileType, space, lcpl, dcpl, H5P_DEFAULT);
    if (ds < 0) ADD_FAILURE() << "cannot create dataset " << path;
    if (!data.empty() &&
        H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
        ADD_FAILURE() << "cannot write dataset " << path;
    H5Dclose(ds);
    H5Sclose(space);
    H5Pclose(dcpl);
    H5Pclose(lcpl);
    return *this;
}

H5Builder& H5Builder::scalar(const std::string& path, double value, hid_t fileType) {
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t ds = H5Dcreate2(mFile, path.c_str(), fileType, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    if (ds < 0 || H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value) < 0)
        ADD_FAILURE() << "cannot write scalar " << path;
    H5Dclose(ds);
    H5Sclose(space);
    H5Pclose(lcpl);
    return *this;
}

H5Builder& H5Builder::attributeArray(const std::string& object, const std::string& name,
                                     const std::vector<double>& values, hid_t fileType,
                                     bool scalar) {
    const hsize_t n = values.size();
    hid_t space = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
    hid_t a = H5Acreate_by_name(mFile, object.c_str(), name.c_str(), fileType, space, H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, H5T_NATIVE_DOUBLE, values.data()) < 0)
        ADD_FAILURE() << "cannot write attribute " << name;
    H5Aclose(a);
    H5Sclose(space);
    return *this;
}

H5Builder& H5Builder::stringArrayAttribute(const std::string& object, const std::string& name,
                                           const std::vector<std::string>& values) {
    std::size_t width = 1;
    for (const std::string& v : values) width = std::max(width, v.size());
    std::vector<char> buf(width * values.size(), '\0');
    for (std::size_t i = 0; i < values.size(); ++i) values[i].copy(&buf[width * i], width);
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, width);
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    const hsize_t n = values.size();
    hid_t space = H5Screate_simple(1, &n, nullptr);
    hid_t a = H5Acreate_by_name(mFile, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, type, buf.data()) < 0)
        ADD_FAILURE() << "cannot write attribute " << name;
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    return *this;
}

H5Builder& H5Builder::hardLink(const std::string& path, const std::string& target) {
    if (H5Lcreate_hard(mFile, target.c_str(), mFile, path.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
        ADD_FAILURE() << "cannot create hard link " << path;
    return *this;
}

H5Builder& H5Builder::hugeFloats(const std::string& path, std::vector<hsize_t> dims) {
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    std::vector<hsize_t> chunk(dims.size(), 1024);
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    hid_t ds =
        H5Dcreate2(mFile, path.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (ds < 0) ADD_FAILURE() << "cannot create huge dataset " << path;
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    return *this;
}

H5Builder& H5Builder::attribute(const std::string& object, const std::string& name, double value) {
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(mFile, object.c_str(), name.c_str(), H5T_IEEE_F64LE, space,
                                H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, H5T_NATIVE_DOUBLE, &value) < 0)
        ADD_FAILURE() << "cannot write attribute " << name;
    H5Aclose(a);
    H5Sclose(space);
    return *this;
}

H5Builder& H5Builder::stringAttribute(const std::string& object, const std::string& name,
                                      const std::string& value) {
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size() + 1);
    hid_t a = H5Acreate_by_name(mFile, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, value.c_str());
    H5Aclose(a);
    H5Tclose(type);
    H5Sclose(space);
    return *this;
}

H5Builder& H5Builder::externalLink(const std::string& path, const std::string& file,
                                   const std::string& object) {
    if (H5Lcreate_external(file.c_str(), object.c_str(), mFile, path.c_str(), H5P_DEFAULT,
                           H5P_DEFAULT) < 0)
        ADD_FAILURE() << "cannot create external link " << path;
    return *this;
}

H5Builder& H5Builder::softLink(const std::string& path, const std::string& target) {
    if (H5Lcreate_soft(target.c_str(), mFile, path.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
        ADD_FAILURE() << "cannot create soft link " << path;
    return *this;
}

void addH5PartStep(H5Builder& b, const std::string& group, const std::vector<double>& xyz,
                   double time) {
    const std::size_t n = xyz.size() / 3;
    std::vector<double> c[3];
    for (int k = 0; k < 3; ++k) {
        c[k].resize(n);
        for (std::size_t i = 0; i < n; ++i) c[k][i] = xyz[3 * i + static_cast<std::size_t>(k)];
    }
    b.group(group);
    b.doubles(group + "/x", c[0]).doubles(group + "/y", c[1]).doubles(group + "/z", c[2]);
    b.attribute(group, "TimeValue", time);
}

std::vector<char> fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int flippedCopiesRefused(const std::string& good, int trials, unsigned seed) {
    const std::vector<char> bytes = fileBytes(good);
    const std::string path = good + ".flipped";
    std::mt19937 rng(seed);
    int refused = 0;
    for (int trial = 0; trial < trials; ++trial) {
        std::vector<char> damaged = bytes;
        const std::size_t span =
            trial % 3 == 0 ? damaged.size() : std::min<std::size_t>(4096, damaged.size());
        for (int k = 0; k < 4; ++k) damaged[rng() % span] ^= static_cast<char>(1 << (rng() % 8));
        std::ofstream(path, std::ios::binary | std::ios::trunc)
            .write(damaged.data(), static_cast<std::streamsize>(damaged.size()));
        try {
            const ingest::Dataset ds = ingest::Dataset::open(path);
            for (std::size_t i = 0; i < ds.stepCount(); ++i)
                ds.readStep(i, {.allAttributes = true});
        } catch (const ingest::IngestError&) {
            ++refused;
        }
    }
    std::filesystem::remove(path);
    return refused;
}

std::string writeRandomCloud(const std::string& path, std::size_t steps, std::size_t n,
                             std::uint32_t seed, float driftX, double dt) {
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 1.0);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> xyz(3 * n);
    std::vector<std::int64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) ids[i] = std::int64_t(i);
    for (std::size_t s = 0; s < steps; ++s) {
        for (std::size_t i = 0; i < n; ++i) {
            xyz[3 * i] = u(rng) + driftX * float(s);
            xyz[3 * i + 1] = u(rng);
            xyz[3 * i + 2] = u(rng);
        }
        w.writeStep(s, dt * double(s), std::span<const float>(xyz), ids);
    }
    w.commit();
    return path;
}

std::size_t filesNamed(const std::filesystem::path& root, const std::string& part) {
    std::size_t n = 0;
    std::error_code ec;
    for (std::filesystem::recursive_directory_iterator it(root, ec), end; !ec && it != end;
         it.increment(ec)) {
        std::error_code e2;
        n += it->is_regular_file(e2) &&
             it->path().filename().string().find(part) != std::string::npos;
    }
    return n;
}

}  // namespace plume::test
