// SPDX-License-Identifier: MIT
// Private to ingest: the layout adapters and how Dataset finds them.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "H5.h"
#include "Series.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Reader.h"

namespace plume::ingest {

/// Rows per chunk when streaming positions: bounds the transient double buffers to 24 MiB.
inline constexpr std::size_t kChunkRows = std::size_t(1) << 20;
/// More steps than any real series has: a damaged header claiming more is refused before
/// anything is allocated per step.
inline constexpr std::size_t kMaxSteps = std::size_t(1) << 24;

/// Streams `count` rows to `out` in chunks; `read(first, n, x, y, z)` fills three arrays
/// of T (double, or float for float32 sources: no conversion inside HDF5).
template <class T>
void streamPositions(std::size_t count, StepAssembler& out,
                     const std::function<void(std::size_t, std::size_t, T*, T*, T*)>& read);

/// Splits `n` interleaved rows of `dim` (2 or 3) values into x, y, z; z = 0 when dim is 2.
template <class T>
void splitRows(const T* rows, std::size_t n, std::size_t dim, T* x, T* y, T* z) {
    if (dim == 3) {  // the common case, without a branch per row
        for (std::size_t i = 0; i < n; ++i)
            x[i] = rows[3 * i], y[i] = rows[3 * i + 1], z[i] = rows[3 * i + 2];
        return;
    }
    for (std::size_t i = 0; i < n; ++i) x[i] = rows[2 * i], y[i] = rows[2 * i + 1], z[i] = T(0);
}

/// The attributes of `available` (one step's) that `request` asks for. Throws naming
/// `object` for a name the step does not have, listing what it has.
std::vector<const AttributeInfo*> requestedAttributes(const std::vector<AttributeInfo>& available,
                                                      const ReadRequest& request,
                                                      const h5::Where& where,
                                                      const std::string& object);
/// A scan failure as StepInfo::problem: the reason, prefixed by the object unless that is the
/// step's own location.
std::string problemText(const IngestError& e, const std::string& location);
/// Adds `a` to `all` unless an attribute of that name is already there.
void addAttribute(std::vector<AttributeInfo>& all, const AttributeInfo& a);

/// A detectable layout: `probe` looks at an open file's structure, cheaply.
struct LayoutEntry {
    const char* name;
    const char* lookedFor;  ///< shown when nothing matches
    bool series;            ///< its steps may be files of their own (a folder or glob opens it)
    std::function<bool(hid_t file)> probe;
    /// `file` is `path` opened; for a folder or a glob, `path` is the candidate that probed.
    std::function<std::unique_ptr<Reader>(h5::Handle file, const std::string& path,
                                          const series::Input& input, const OpenOptions& options)>
        open;
};

/// All detectable layouts, in probing order.
const std::vector<LayoutEntry>& detectableLayouts();

bool probeH5Part(hid_t file);
std::unique_ptr<Reader> openH5Part(h5::Handle file, const std::string& path,
                                   const OpenOptions& options);
bool probeOpenPmd(hid_t file);
std::unique_ptr<Reader> openOpenPmd(h5::Handle file, const std::string& path,
                                    const series::Input& input, const OpenOptions& options);
bool probeH5md(hid_t file);
std::unique_ptr<Reader> openH5md(h5::Handle file, const std::string& path,
                                 const OpenOptions& options);
bool probePartType(hid_t file);
std::unique_ptr<Reader> openPartType(h5::Handle file, const std::string& path,
                                     const series::Input& input, const OpenOptions& options);
std::unique_ptr<Reader> openPlain(h5::Handle file, const std::string& path,
                                  const PlainLayout& layout);

}  // namespace plume::ingest
