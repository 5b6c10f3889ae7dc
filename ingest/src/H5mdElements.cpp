// SPDX-License-Identifier: MIT
#include "H5mdElements.h"

#include <cmath>
#include <cstdio>
#include <map>

namespace plume::ingest::h5md {

namespace {

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

// `step` or `time` of a time-dependent element: an explicit [frames] array, or in fixed mode a
// scalar interval with an `offset` attribute. Cuts `e.frames` to an explicit array's length.
template <class T>
std::optional<std::vector<T>> sampling(hid_t file, Element& e, const char* which,
                                       const h5::Where& where, util::WarningLog& log) {
    const std::string path = e.path + "/" + which;
    const h5::Kind kind = h5::kindOf(file, path, where);
    if (kind == h5::Kind::Missing) return std::nullopt;
    if (kind != h5::Kind::Dataset) where.fail(path, "is not a dataset");
    const h5::Handle ds = h5::openDataset(file, path, where);
    const h5::Shape shape = h5::shapeOf(ds.get(), path, where);
    std::vector<T> out;
    if (shape.dims.empty()) {
        double interval = 0;
        h5::readDoubles(ds.get(), {}, {}, &interval, path, where);
        const double offset = h5::numericAttribute(ds.get(), "offset", path, where).value_or(0);
        for (std::size_t i = 0; i < e.frames; ++i)
            out.push_back(static_cast<T>(offset + interval * static_cast<double>(i)));
        return out;
    }
    if (shape.dims.size() != 1)
        where.fail(path, "has rank " + std::to_string(shape.dims.size()) +
                             ", expected a scalar (fixed mode) or one entry per frame");
    std::vector<double> values(std::min<std::size_t>(shape.dims[0], e.frames));
    h5::readDoubles(ds.get(), {0}, {values.size()}, values.data(), path, where);
    if (values.size() < e.frames) {
        log.add("short", path + " has " + std::to_string(values.size()) + " entries for " +
                             std::to_string(e.frames) + " frames of " + e.value +
                             ": only the first " + std::to_string(values.size()) +
                             " frames are read");
        e.frames = values.size();
    }
    for (std::size_t i = 0; i < e.frames; ++i) out.push_back(static_cast<T>(values[i]));
    return out;
}

std::string unitOf(hid_t loc) {
    for (const char* key : {"unit", "units"})
        if (auto u = h5::fixedStringAttribute(loc, key)) return *u;
    return "";
}

}  // namespace

std::size_t Element::width() const {
    std::size_t w = 1;
    for (std::size_t d = timeDependent ? 2 : 1; d < shape.dims.size(); ++d) w *= shape.dims[d];
    return w;
}

Element scanElement(hid_t file, const std::string& path, const h5::Where& where,
                    util::WarningLog& log) {
    Element e;
    e.path = path;
    const h5::Kind kind = h5::kindOf(file, path, where);
    if (kind == h5::Kind::Missing) where.fail(path, "no such element");
    if (kind == h5::Kind::Other) where.fail(path, "is neither a group nor a dataset");
    if (kind == h5::Kind::Dataset) {
        e.value = path;
    } else {
        e.value = path + "/value";
        if (h5::kindOf(file, e.value, where) == h5::Kind::Missing)
            where.fail(path, "has no value dataset (an empty element)");
        e.timeDependent = true;
    }
    const h5::Handle ds = h5::openDataset(file, e.value, where);
    e.shape = h5::shapeOf(ds.get(), e.value, where);
    if (e.shape.dims.size() < (e.timeDependent ? 2u : 1u))
        where.fail(e.value, "has rank " + std::to_string(e.shape.dims.size()) +
                                ", too few dimensions for particle data");
    e.unit = unitOf(ds.get());
    if (e.timeDependent) {
        e.frames = e.shape.dims[0];
        if (e.frames > kMaxSteps)
            where.fail(e.value, "declares " + std::to_string(e.frames) +
                                    " frames, more than any real series (damaged file?)");
        const h5::Handle g = h5::openGroup(file, path, where);
        if (e.unit.empty()) e.unit = unitOf(g.get());
        e.steps = sampling<std::int64_t>(file, e, "step", where, log);
        e.times = sampling<double>(file, e, "time", where, log);
        // A time array cut the frames after step was read: keep both the same length.
        if (e.steps && e.steps->size() > e.frames) e.steps->resize(e.frames);
    }
    return e;
}

std::vector<std::int64_t> matchFrames(const Element& reference, const Element& e) {
    std::vector<std::int64_t> out(reference.frames, -1);
    if (!e.timeDependent) {
        std::fill(out.begin(), out.end(), 0);
        return out;
    }
    if (reference.steps && e.steps) {
        std::map<std::int64_t, std::size_t> index;
        for (std::size_t j = 0; j < e.frames; ++j) index.emplace((*e.steps)[j], j);
        for (std::size_t i = 0; i < reference.frames; ++i)
            if (auto it = index.find((*reference.steps)[i]); it != index.end())
                out[i] = static_cast<std::int64_t>(it->second);
        return out;
    }
    for (std::size_t i = 0; i < reference.frames && i < e.frames; ++i)
        out[i] = static_cast<std::int64_t>(i);
    return out;
}

std::string Box::describe() const {
    std::string s;
    for (const std::string& b : boundary) s += (s.empty() ? "" : " ") + b;
    if (edges.empty()) return s + (s.empty() ? "" : ", ") + "no edges";
    const auto& m = edges.front();
    const auto d = static_cast<std::size_t>(dimension);
    bool diagonal = true;
    std::string diag;
    for (std::size_t r = 0; r < d; ++r)
        for (std::size_t c = 0; c < d; ++c)
            if (r == c)
                diag += (diag.empty() ? "" : " x ") + num(m[r * 3 + c]);
            else
                diagonal = diagonal && m[r * 3 + c] == 0.0;
    return s + ", edges " + (diagonal ? diag : "triclinic") +
           (timeDependent ? " (time-dependent, " + std::to_string(edges.size()) + " frames)"
                          : " (static)");
}

namespace {

// Why box edges (D×D, rows the edge vectors) cannot unwrap positions, or "" when they can:
// every value finite and the box of positive volume, right-handed (a cuboid: each edge > 0).
std::string edgeProblem(const std::array<double, 9>& m, std::size_t d, bool cuboid) {
    for (std::size_t k = 0; k < 9; ++k)
        if (!std::isfinite(m[k])) return "an edge value is not finite (" + num(m[k]) + ")";
    if (cuboid) {
        for (std::size_t k = 0; k < d; ++k)
            if (!(m[k * 3 + k] > 0))
                return "edge " + std::to_string(k) + " is " + num(m[k * 3 + k]) +
                       " (edges must be positive)";
        return "";
    }
    const double det = d == 2 ? m[0] * m[4] - m[1] * m[3]
                              : m[0] * (m[4] * m[8] - m[5] * m[7]) -
                                    m[1] * (m[3] * m[8] - m[5] * m[6]) +
                                    m[2] * (m[3] * m[7] - m[4] * m[6]);
    if (!(det > 0))
        return "the edge vectors span a volume of " + num(det) +
               " (they must span a positive volume)";
    return "";
}

}  // namespace

std::optional<Box> scanBox(hid_t file, const std::string& group, const Element& position,
                           const h5::Where& where, util::WarningLog& log) {
    const std::string path = group + "/box";
    if (h5::kindOf(file, path, where) != h5::Kind::Group) return std::nullopt;
    Box box;
    const h5::Handle g = h5::openGroup(file, path, where);
    box.dimension = static_cast<int>(
        h5::numericAttribute(g.get(), "dimension", path, where).value_or(double(position.width())));
    if (box.dimension != 2 && box.dimension != 3)
        where.fail(path, "dimension " + std::to_string(box.dimension) + " (expected 2 or 3)");
    box.boundary =
        h5::stringArrayAttribute(g.get(), "boundary").value_or(std::vector<std::string>{});
    if (h5::kindOf(file, path + "/edges", where) == h5::Kind::Missing) return box;
    const Element edges = scanElement(file, path + "/edges", where, log);
    const auto d = static_cast<std::size_t>(box.dimension);
    // Values per frame: everything after the frame dimension (edges has no particle one).
    const std::size_t w = edges.shape.elements() / (edges.timeDependent ? edges.shape.dims[0] : 1);
    if (w != d && w != d * d)
        where.fail(edges.value, "holds " + std::to_string(w) + " values per frame; expected " +
                                    std::to_string(d) + " (a cuboid) or " + std::to_string(d * d) +
                                    " (edge vectors)");
    box.timeDependent = edges.timeDependent;
    if (edges.timeDependent && edges.shape.dims.size() != (w == d ? 2u : 3u))
        where.fail(edges.value, "has rank " + std::to_string(edges.shape.dims.size()) +
                                    ", expected [T][D] or [T][D][D]");
    std::vector<double> all(edges.frames * w);
    const h5::Handle ds = h5::openDataset(file, edges.value, where);
    std::vector<hsize_t> start(edges.shape.dims.size(), 0), count = edges.shape.dims;
    if (edges.timeDependent) count[0] = edges.frames;
    h5::readDoubles(ds.get(), start, count, all.data(), edges.value, where);
    for (std::size_t f = 0; f < edges.frames; ++f) {
        std::array<double, 9> m{};
        for (std::size_t r = 0; r < d; ++r)
            for (std::size_t c = 0; c < d; ++c)
                m[r * 3 + c] = w == d ? (r == c ? all[f * w + r] : 0.0) : all[f * w + r * d + c];
        box.edges.push_back(m);
    }
    box.frameOf = matchFrames(position, edges);
    // Unwrapping adds image · edge: a zero, negative or non-finite edge would fold every
    // image onto one place (or mirror it). Such frames are not used; their steps stay wrapped.
    std::size_t badSteps = 0;
    std::string example;
    for (std::int64_t& f : box.frameOf) {
        if (f < 0) continue;
        const std::string why = edgeProblem(box.edges[std::size_t(f)], d, w == d);
        if (why.empty()) continue;
        if (example.empty()) example = "frame " + std::to_string(f) + ": " + why;
        f = -1;
        ++badSteps;
    }
    if (badSteps > 0)
        log.add("badedges", edges.value + " " + example + "; positions of " +
                                std::to_string(badSteps) + " of " +
                                std::to_string(box.frameOf.size()) +
                                " steps are left wrapped (not unwrapped with these edges)");
    return box;
}

}  // namespace plume::ingest::h5md
