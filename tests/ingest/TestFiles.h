// SPDX-License-Identifier: MIT
// Test fixtures: temporary folders and a small HDF5 builder for files the readers must
// accept or refuse (the tests write every malformed file themselves).
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <optional>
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

/// How a dataset is stored: chunked (with gzip when `gzip` > 0) and an explicit fill value.
struct Storage {
    std::vector<hsize_t> chunk;  ///< empty: contiguous
    int gzip = 0;
    bool shuffle = false;
    std::optional<double> fill;  ///< H5Pset_fill_value, converted to the dataset's type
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
    /// Any numeric file type (H5T_STD_I32LE, H5T_STD_U64LE, H5T_IEEE_F32LE, ...) from doubles;
    /// `dims` empty: one dimension of data.size(); `storage` for chunks, gzip, fill values.
    H5Builder& numbers(const std::string& path, const std::vector<double>& data,
                       std::vector<hsize_t> dims, hid_t fileType, const Storage& storage = {});
    /// A scalar (rank 0) dataset, as H5MD's fixed-mode step and time.
    H5Builder& scalar(const std::string& path, double value, hid_t fileType = H5T_IEEE_F64LE);
    /// A chunked dataset of the given extent with nothing written (tiny on disk).
    H5Builder& hugeFloats(const std::string& path, std::vector<hsize_t> dims);
    H5Builder& attribute(const std::string& object, const std::string& name, double value);
    H5Builder& stringAttribute(const std::string& object, const std::string& name,
                               const std::string& value);
    /// A numeric attribute array (`scalar`: one value in a rank-0 dataspace) of `fileType`.
    H5Builder& attributeArray(const std::string& object, const std::string& name,
                              const std::vector<double>& values, hid_t fileType = H5T_IEEE_F64LE,
                              bool scalar = false);
    /// A fixed-length string array attribute (H5MD's box boundary).
    H5Builder& stringArrayAttribute(const std::string& object, const std::string& name,
                                    const std::vector<std::string>& values);
    /// A second name for an existing object (H5MD writers share step/time this way).
    H5Builder& hardLink(const std::string& path, const std::string& target);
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

/// An H5Part sequence of `steps` steps of `n` particles uniform in the unit cube (ids 0..n-1,
/// SeedVolume 1), moved by `driftX` along x per step, step s at time s * dt; the same `seed`
/// gives the same file. Returns `path`.
std::string writeRandomCloud(const std::string& path, std::size_t steps, std::size_t n,
                             std::uint32_t seed, float driftX = 0.0f, double dt = 0.1);

/// Regular files below `root` whose names contain `part` (0 when `root` does not exist).
std::size_t filesNamed(const std::filesystem::path& root, const std::string& part);

/// Bytes of a file, for checking that readers never write to their input.
std::vector<char> fileBytes(const std::string& path);

/// Opens and reads (all steps, all attributes) `trials` copies of `good` with four bits
/// flipped each, mostly in the metadata near the front; returns how many were refused. An
/// exception other than IngestError (or a crash) fails the test. The seeds the tests use give
/// copies that stay clear of HDF5 1.10's own unchecked decoders (attribute messages,
/// decompressed chunk sizes), which read out of bounds and would trip a sanitizer build.
int flippedCopiesRefused(const std::string& good, int trials, unsigned seed);

}  // namespace plume::test
