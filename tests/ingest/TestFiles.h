// SPDX-License-Identifier: MIT
// Test fixtures: temporary folders and a small HDF5 builder for files the readers must
// accept or refuse (the tests write every malformed file themselves).
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace plume::test {

/// A fresh folder under the system temp dir, removed with its contents on destruction.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return mPath; }
    std::string file(const std::string& name) const { return (mPath / name).string(); }

private:
    std::filesystem::path mPath;
};

/// Builds an HDF5 file object by object; every call aborts the test on failure.
class H5Builder {
public:
    explicit H5Builder(const std::string& path);
    ~H5Builder();
    H5Builder(const H5Builder&) = delete;
    H5Builder& operator=(const H5Builder&) = delete;

    H5Builder& group(const std::string& path);
    H5Builder& floats(const std::string& path, const std::vector<float>& data,
                      std::vector<hsize_t> dims = {});
    H5Builder& doubles(const std::string& path, const std::vector<double>& data,
                       std::vector<hsize_t> dims = {});
    H5Builder& int64s(const std::string& path, const std::vector<std::int64_t>& data,
                      std::vector<hsize_t> dims = {});
    H5Builder& strings(const std::string& path, const std::vector<std::string>& data);
    /// A chunked dataset of the given extent with nothing written (tiny on disk).
    H5Builder& hugeFloats(const std::string& path, std::vector<hsize_t> dims);
    H5Builder& attribute(const std::string& object, const std::string& name, double value);
    H5Builder& stringAttribute(const std::string& object, const std::string& name,
                               const std::string& value);
    H5Builder& externalLink(const std::string& path, const std::string& file,
                            const std::string& object);
    H5Builder& softLink(const std::string& path, const std::string& target);
    void close();

private:
    hid_t mFile = -1;
};

/// A standard H5Part step group: /Step#<n> with x, y, z (float64) and TimeValue.
void addH5PartStep(H5Builder& b, const std::string& group, const std::vector<double>& xyz,
                   double time);

/// Bytes of a file, for checking that readers never write to their input.
std::vector<char> fileBytes(const std::string& path);

}  // namespace plume::test
