// SPDX-License-Identifier: MIT
// Private to the H5MD reader: elements (time-dependent groups with value, step and time, or
// time-independent datasets), how their frames line up with position's, and the box.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "Readers.h"
#include "Util.h"

namespace plume::ingest::h5md {

/// An H5MD element.
struct Element {
    std::string path;   ///< the element: a group (time-dependent) or a dataset
    std::string value;  ///< its value dataset
    bool timeDependent = false;
    h5::Shape shape;         ///< of value
    std::size_t frames = 1;  ///< usable frames: value's, cut to an explicit step or time
    std::optional<std::vector<std::int64_t>> steps;  ///< per usable frame
    std::optional<std::vector<double>> times;        ///< per usable frame
    std::string unit;                                ///< its `unit` (or `units`) attribute

    /// Values per particle row (the product of the dimensions after the particle one).
    std::size_t width() const;
    /// Rows (particles) per frame.
    std::size_t rows() const { return shape.dims[timeDependent ? 1 : 0]; }
};

/// Scans the element at `path`; step and time may be explicit arrays or, in fixed mode,
/// scalars with an `offset` attribute. A step or time shorter than value cuts the frames
/// (with a warning). Throws IngestError for a missing element, one without value, strings...
Element scanElement(hid_t file, const std::string& path, const h5::Where& where,
                    util::WarningLog& log);

/// For each frame of `reference` the frame of `e` at the same step: by step number when both
/// have steps, else by index; -1 where `e` has none. A time-independent `e` gives 0.
std::vector<std::int64_t> matchFrames(const Element& reference, const Element& e);

/// Reads rows [first, first + n) of frame `frame` of `e`, every value per row, through
/// `read` (h5::readFloats, readDoubles, readIds, ...).
template <class T, class ReadFn>
auto readRows(hid_t dataset, const Element& e, std::size_t frame, std::size_t first, std::size_t n,
              T* out, const h5::Where& where, ReadFn read) {
    std::vector<hsize_t> start, count;
    if (e.timeDependent) start.push_back(frame), count.push_back(1);
    start.push_back(first), count.push_back(n);
    for (std::size_t d = start.size(); d < e.shape.dims.size(); ++d)
        start.push_back(0), count.push_back(e.shape.dims[d]);
    return read(dataset, start, count, out, e.value, where);
}

/// A particle group's box. `edges` holds D×D matrices, row k the k-th edge vector (a vector
/// `edges` gives a diagonal one), one per box frame.
struct Box {
    int dimension = 3;
    std::vector<std::string> boundary;
    bool timeDependent = false;
    std::vector<std::array<double, 9>> edges;  ///< empty: the box has no edges
    std::vector<std::int64_t> frameOf;         ///< per position frame: index into edges or -1
    std::string describe() const;
};

/// The box of `group` (nullopt when it has none), lined up with `position`'s frames.
std::optional<Box> scanBox(hid_t file, const std::string& group, const Element& position,
                           const h5::Where& where, util::WarningLog& log);

}  // namespace plume::ingest::h5md
