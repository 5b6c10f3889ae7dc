// SPDX-License-Identifier: MIT
// Private to ingest: the layout adapters and how Dataset finds them.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "H5.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Reader.h"

namespace plume::ingest {

/// Rows per chunk when streaming positions: bounds the transient double buffers to 24 MiB.
inline constexpr std::size_t kChunkRows = std::size_t(1) << 20;

/// Streams `count` rows to `out` in chunks; `read(first, n, x, y, z)` fills three arrays
/// of T (double, or float for float32 sources: no conversion inside HDF5).
template <class T>
void streamPositions(std::size_t count, StepAssembler& out,
                     const std::function<void(std::size_t, std::size_t, T*, T*, T*)>& read);

/// A detectable layout: `probe` looks at an open file's structure, cheaply.
struct LayoutEntry {
    const char* name;
    const char* lookedFor;  ///< shown when nothing matches
    std::function<bool(hid_t file)> probe;
    std::function<std::unique_ptr<Reader>(h5::Handle file, const std::string& path,
                                          const OpenOptions& options)>
        open;
};

/// All detectable layouts, in probing order.
const std::vector<LayoutEntry>& detectableLayouts();

bool probeH5Part(hid_t file);
std::unique_ptr<Reader> openH5Part(h5::Handle file, const std::string& path,
                                   const OpenOptions& options);
std::unique_ptr<Reader> openPlain(h5::Handle file, const std::string& path,
                                  const PlainLayout& layout);

}  // namespace plume::ingest
