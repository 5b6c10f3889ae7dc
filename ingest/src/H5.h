// SPDX-License-Identifier: MIT
// Private to ingest: RAII handles over the HDF5 C API and checked helpers. Every failure
// becomes an IngestError naming the file, the object and the step; HDF5's own error
// printing is switched off for the calling thread before the first call.
#pragma once
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "plume/ingest/Error.h"
#include "plume/ingest/Types.h"

namespace plume::ingest::h5 {

/// Switches HDF5's automatic error printing off for this thread (idempotent, cheap).
void quiet() noexcept;

/// One HDF5 identifier of any kind; closes it with H5Idec_ref-like semantics on destruction.
class Handle {
  public:
    Handle() noexcept = default;
    explicit Handle(hid_t id) noexcept : mId(id) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : mId(o.mId) { o.mId = H5I_INVALID_HID; }
    Handle& operator=(Handle&& o) noexcept;
    ~Handle() { reset(); }

    hid_t get() const noexcept { return mId; }
    explicit operator bool() const noexcept { return mId >= 0; }
    void reset() noexcept;

  private:
    hid_t mId = H5I_INVALID_HID;
};

/// Error context: which file, and which step (if any), the following calls concern.
struct Where {
    std::string file;
    std::optional<std::size_t> step;

    [[noreturn]] void fail(const std::string& object, const std::string& reason) const;
};

enum class Kind { Missing, Group, Dataset, Other };

/// Opens `path` read-only. Throws IngestError (not HDF5, truncated, unreadable).
Handle openFile(const std::string& path);
/// True when `path` starts with the HDF5 signature (checked before handing it to HDF5).
bool hasHdf5Signature(const std::string& path);

/// Kind of the object at link `name` inside `loc` (relative or absolute path). External
/// links and user-defined links are refused: a source file is never allowed to pull in
/// another file behind the user's back.
Kind kindOf(hid_t loc, const std::string& name, const Where& where);
Handle openGroup(hid_t loc, const std::string& name, const Where& where);
Handle openDataset(hid_t loc, const std::string& name, const Where& where);
/// Names of the links in group `loc`, in name order.
std::vector<std::string> linkNames(hid_t loc, const std::string& groupPath, const Where& where);

/// Shape and element type of a dataset.
struct Shape {
    std::vector<hsize_t> dims;
    ScalarType type = ScalarType::Float32;
    std::size_t elements() const;
};
/// Throws when the element type is not an integer or float (strings, compounds, ...), or when
/// the dataset is compressed with a filter this HDF5 library lacks (checked here, at scan, so
/// the step is marked unreadable at open rather than failing on read).
Shape shapeOf(hid_t dataset, const std::string& object, const Where& where);

/// Reads a hyperslab of a numeric dataset converting to double / float.
/// `start` and `count` have the dataset's rank, or fewer entries when every dimension left
/// out has extent 1 (a [N][1] dataset read as [N]); any other rank is refused, naming the
/// shape. `out` receives prod(count) values.
void readDoubles(hid_t dataset, const std::vector<hsize_t>& start,
                 const std::vector<hsize_t>& count, double* out, const std::string& object,
                 const Where& where);
void readFloats(hid_t dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
                float* out, const std::string& object, const Where& where);
/// Rows first, first + stride, ... (`count` of them) of a 1-D dataset ([N] or [N][1]) as
/// float / double: a strided selection, so HDF5 converts only those rows (ReadRequest::stride).
void readFloatsStrided(hid_t dataset, hsize_t first, hsize_t count, hsize_t stride, float* out,
                       const std::string& object, const Where& where);
void readDoublesStrided(hid_t dataset, hsize_t first, hsize_t count, hsize_t stride, double* out,
                        const std::string& object, const Where& where);
/// Reads values as stored, into the native memory type of `type` (no conversion in HDF5).
void readStored(hid_t dataset, ScalarType type, const std::vector<hsize_t>& start,
                const std::vector<hsize_t>& count, void* out, const std::string& object,
                const Where& where);
/// Bytes of one value of `type`.
std::size_t sizeOf(ScalarType type) noexcept;
/// Particle ids as stored: uint64 ids keep their bits (ids at or above 2^63 read as negative
/// int64 instead of saturating into one value and merging particles), int types convert
/// exactly, float ids truncate with NaN as INT64_MIN. Returns how many float ids were NaN or
/// infinite (0 for integer datasets). Every reader reads ids through this.
std::size_t readIds(hid_t dataset, const std::vector<hsize_t>& start,
                    const std::vector<hsize_t>& count, std::int64_t* out, const std::string& object,
                    const Where& where);
/// The fill value of a dataset when its writer set one explicitly (converted to int64).
std::optional<std::int64_t> userFillValue(hid_t dataset, const std::string& object,
                                          const Where& where);

/// Scalar numeric attribute `name` on `loc` (first element of a 1-element array too), or
/// nullopt when absent. Throws when present but not numeric.
std::optional<double> numericAttribute(hid_t loc, const std::string& name,
                                       const std::string& object, const Where& where);
/// Every value of numeric attribute `name` (a scalar gives one), or nullopt when absent.
/// Throws when present but not numeric, empty or unexpectedly large.
std::optional<std::vector<double>> numericArrayAttribute(hid_t loc, const std::string& name,
                                                         const std::string& object,
                                                         const Where& where);
/// String attribute, or nullopt when absent or not a string.
std::optional<std::string> stringAttribute(hid_t loc, const std::string& name);
/// Like stringAttribute, but a variable-length string counts as absent. Those live in the
/// global heap, and HDF5 1.10 reading one from a damaged heap can crash or hang: not worth it
/// for attributes shown only for information (creator, units).
std::optional<std::string> fixedStringAttribute(hid_t loc, const std::string& name);
/// Every entry of a fixed-length string attribute (a scalar gives one), or nullopt when
/// absent, not strings, or variable-length (informational only, as above).
std::optional<std::vector<std::string>> stringArrayAttribute(hid_t loc, const std::string& name);
/// Names of the attributes on `loc`.
std::vector<std::string> attributeNames(hid_t loc);

}  // namespace plume::ingest::h5
