// SPDX-License-Identifier: MIT
// H5Part: one group `Step#<n>` per step at the root, one 1-D dataset per quantity.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <type_traits>

#include "Readers.h"
#include "Util.h"

namespace plume::ingest {

namespace {

constexpr std::string_view kStepPrefix = "Step#";

struct StepLayout {
    std::string group;      // "/Step#3"
    std::string coords[3];  // dataset names of x, y, z
    std::string id;         // empty when absent
    bool float32 = false;   // all three coordinates stored as float32
    std::vector<AttributeInfo> attributes;
};

// Splits "velocity_2" into ("velocity", 2); false when there is no numeric suffix.
bool splitVectorPart(const std::string& name, std::string& base, std::uint64_t& index) {
    const auto us = name.rfind('_');
    if (us == std::string::npos || us == 0) return false;
    base = name.substr(0, us);
    return util::parseIndex(std::string_view(name).substr(us + 1), index);
}

class H5PartReader final : public Reader {
  public:
    H5PartReader(h5::Handle file, std::string path)
        : mFile(std::move(file)), mPath(std::move(path)) {
        scan();
    }

    std::string layout() const override { return "H5Part"; }
    std::size_t stepCount() const override { return mSteps.size(); }
    const StepInfo& step(std::size_t i) const override { return mSteps.at(i); }
    std::vector<AttributeInfo> attributes() const override { return mAttributes; }
    bool hasIds() const override { return mAllIds; }
    std::vector<std::string> warnings() const override { return mWarnings.lines(); }
    std::string layoutSignature() const override { return mSignature; }
    std::vector<std::string> files() const override { return {mPath}; }
    std::optional<double> seedVolume() const override { return mSeedVolume; }
    std::vector<std::pair<std::string, std::string>> properties() const override {
        return mProperties;
    }

    /// A strided read of the positions alone (a preview's sample); ids and attributes are read
    /// whole and subsampled by Dataset.
    bool readsStrided(const ReadRequest& r) const override {
        return !r.ids && !r.allAttributes && r.attributes.empty();
    }

    void readStep(std::size_t i, const ReadRequest& request, StepAssembler& out) const override {
        const StepInfo& info = mSteps.at(i);
        const h5::Where where{mPath, i};
        if (info.problem) where.fail(info.location, *info.problem);
        const StepLayout& sl = mLayouts[i];
        const h5::Handle group = h5::openGroup(mFile.get(), sl.group, where);
        // Every stride-th row (a preview: out was declared ceil(count / stride) rows), else all.
        const std::size_t stride = std::max<std::size_t>(1, request.stride);
        h5::Handle coords[3];
        for (int c = 0; c < 3; ++c) coords[c] = h5::openDataset(group.get(), sl.coords[c], where);
        auto read = [&](std::size_t first, std::size_t n, auto* x, auto* y, auto* z) {
            decltype(x) dst[3] = {x, y, z};
            for (int c = 0; c < 3; ++c) {
                const std::string object = sl.group + "/" + sl.coords[c];
                if constexpr (std::is_same_v<decltype(x), float*>) {
                    if (stride > 1)
                        h5::readFloatsStrided(coords[c].get(), first * stride, n, stride, dst[c],
                                              object, where);
                    else
                        h5::readFloats(coords[c].get(), {first}, {n}, dst[c], object, where);
                } else if (stride > 1) {
                    h5::readDoublesStrided(coords[c].get(), first * stride, n, stride, dst[c],
                                           object, where);
                } else {
                    h5::readDoubles(coords[c].get(), {first}, {n}, dst[c], object, where);
                }
            }
        };
        const std::size_t rows = (info.count + stride - 1) / stride;
        if (sl.float32)
            streamPositions<float>(rows, out, read);
        else
            streamPositions<double>(rows, out, read);
        if (stride > 1) return;  // positions alone (readsStrided)
        if (request.ids && !sl.id.empty()) {
            std::vector<std::int64_t> ids = out.idBuffer();
            const h5::Handle ds = h5::openDataset(group.get(), sl.id, where);
            const std::string object = sl.group + "/" + sl.id;
            StepAssembler::IdOrder order;
            const std::size_t nonFinite = readIdChunks(
                info.count, ids.data(), order, [&](std::size_t f, std::size_t n, std::int64_t* p) {
                    return h5::readIds(ds.get(), {f}, {n}, p, object, where);
                });
            out.ids(std::move(ids), nonFinite, &order);
        }
        for (const AttributeInfo* a : selectAttributes(sl, request, where))
            out.attribute(a->name, a->components,
                          readAttribute(group.get(), sl, *a, info.count, out, where));
    }

  private:
    std::vector<const AttributeInfo*> selectAttributes(const StepLayout& sl,
                                                       const ReadRequest& request,
                                                       const h5::Where& where) const {
        std::vector<const AttributeInfo*> chosen;
        if (request.allAttributes) {
            for (const AttributeInfo& a : sl.attributes) chosen.push_back(&a);
            return chosen;
        }
        for (const std::string& name : request.attributes) {
            auto it = std::find_if(sl.attributes.begin(), sl.attributes.end(),
                                   [&](const AttributeInfo& a) { return a.name == name; });
            if (it == sl.attributes.end()) {
                std::string have;
                for (const AttributeInfo& a : sl.attributes)
                    have += (have.empty() ? "" : ", ") + a.name;
                where.fail(sl.group, "no attribute '" + name + "' in this step (it has: " +
                                         (have.empty() ? "none" : have) + ")");
            }
            chosen.push_back(&*it);
        }
        return chosen;
    }

    std::vector<float> readAttribute(hid_t group, const StepLayout& sl, const AttributeInfo& a,
                                     std::size_t count, StepAssembler& out,
                                     const h5::Where& where) const {
        const std::size_t comps = static_cast<std::size_t>(a.components);
        std::vector<float> values = out.attributeBuffer(a.name, a.components);
        if (a.sources.size() == 1) {  // one dataset, [N] or [N][C]: already interleaved
            const h5::Handle ds = h5::openDataset(group, a.sources[0], where);
            std::vector<hsize_t> start{0}, cnt{count};
            if (comps > 1) start.push_back(0), cnt.push_back(comps);
            h5::readFloats(ds.get(), start, cnt, values.data(), sl.group + "/" + a.sources[0],
                           where);
            return values;
        }
        std::vector<float> part(count);
        for (std::size_t c = 0; c < comps; ++c) {
            const h5::Handle ds = h5::openDataset(group, a.sources[c], where);
            h5::readFloats(ds.get(), {0}, {count}, part.data(), sl.group + "/" + a.sources[c],
                           where);
            for (std::size_t r = 0; r < count; ++r) values[r * comps + c] = part[r];
        }
        return values;
    }

    void scan() {
        const h5::Where fileWhere{mPath, std::nullopt};
        struct Found {
            std::uint64_t number;
            std::string name;
        };
        std::vector<Found> found;
        for (const std::string& name : h5::linkNames(mFile.get(), "/", fileWhere)) {
            std::uint64_t n = 0;
            if (name.compare(0, kStepPrefix.size(), kStepPrefix) != 0) continue;
            if (!util::parseIndex(std::string_view(name).substr(kStepPrefix.size()), n)) {
                mWarnings.add("badname", "group '" + name + "' ignored: not Step#<number>");
                continue;
            }
            found.push_back({n, name});
        }
        std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
            return a.number != b.number ? a.number < b.number : util::naturalLess(a.name, b.name);
        });
        for (std::size_t k = 1; k < found.size(); ++k)
            if (found[k].number == found[k - 1].number)
                mWarnings.add("dupnumber", "steps '" + found[k - 1].name + "' and '" +
                                               found[k].name + "' have the same number");
        util::Fingerprint fp;
        mAllIds = !found.empty();
        for (std::size_t i = 0; i < found.size(); ++i) {
            StepInfo info;
            StepLayout sl;
            sl.group = "/" + found[i].name;
            info.location = sl.group;
            info.time = static_cast<double>(i);
            try {
                scanStep(i, sl, info, fp);
            } catch (const IngestError& e) {
                info.problem = e.reason();
                if (!e.object().empty() && e.object() != sl.group)
                    info.problem = e.object() + ": " + e.reason();
                mWarnings.add("problem", "step " + std::to_string(i) + " (" + sl.group +
                                             ") cannot be read: " + *info.problem);
            }
            if (sl.id.empty() && !info.problem) mAllIds = false;
            mSteps.push_back(std::move(info));
            mLayouts.push_back(std::move(sl));
        }
        mSignature = fp.hex();
        readFileAttributes(fileWhere);
    }

    void scanStep(std::size_t i, StepLayout& sl, StepInfo& info, util::Fingerprint& fp) {
        const h5::Where where{mPath, i};
        const h5::Handle group = h5::openGroup(mFile.get(), sl.group, where);
        try {
            if (auto t = h5::numericAttribute(group.get(), "TimeValue", sl.group, where)) {
                info.time = *t;
                info.timeFromFile = true;
            } else {
                mWarnings.add("notime", "no TimeValue attribute in " + sl.group +
                                            ": the step index stands in for the time");
            }
        } catch (const IngestError& e) {
            mWarnings.add("badtime", std::string(e.what()) + "; the step index is used instead");
        }
        const std::vector<std::string> names = h5::linkNames(group.get(), sl.group, where);
        static const char* const kCoordNames[2][3] = {{"x", "y", "z"},
                                                      {"coords_0", "coords_1", "coords_2"}};
        for (const auto& set : kCoordNames) {
            std::string hit[3];
            for (const std::string& n : names)
                for (int c = 0; c < 3; ++c)
                    if (util::iequals(n, set[c])) hit[c] = n;
            if (!hit[0].empty() && !hit[1].empty() && !hit[2].empty()) {
                for (int c = 0; c < 3; ++c) sl.coords[c] = hit[c];
                break;
            }
        }
        if (sl.coords[0].empty())
            where.fail(sl.group, "missing coordinates (looked for x, y, z or Coords_0..2)");

        // Shapes of every member, refusing external links and non-datasets where data belongs.
        std::map<std::string, h5::Shape> shapes;
        for (const std::string& n : names) {
            const std::string object = sl.group + "/" + n;
            const bool isCoord = n == sl.coords[0] || n == sl.coords[1] || n == sl.coords[2];
            h5::Kind kind;
            try {
                kind = h5::kindOf(group.get(), n, where);
            } catch (const IngestError& e) {
                if (isCoord) throw;
                mWarnings.add("skip:" + n, std::string(e.what()) + "; skipped");
                continue;
            }
            if (kind != h5::Kind::Dataset) {
                if (isCoord) where.fail(object, "is a group where a dataset was expected");
                continue;
            }
            try {
                const h5::Handle ds = h5::openDataset(group.get(), n, where);
                shapes[n] = h5::shapeOf(ds.get(), object, where);
            } catch (const IngestError& e) {
                if (isCoord) throw;
                mWarnings.add("skip:" + n, std::string(e.what()) + "; skipped");
            }
        }
        const h5::Shape& x = shapes.at(sl.coords[0]);
        auto rows = [](const h5::Shape& s) -> std::optional<std::size_t> {
            if (s.dims.size() == 1) return s.dims[0];
            if (s.dims.size() == 2 && s.dims[1] == 1) return s.dims[0];
            return std::nullopt;
        };
        for (int c = 0; c < 3; ++c) {
            const h5::Shape& s = shapes.at(sl.coords[c]);
            if (!rows(s))
                where.fail(
                    sl.group + "/" + sl.coords[c],
                    "has rank " + std::to_string(s.dims.size()) + ", expected a 1-D dataset");
        }
        info.count = *rows(x);
        sl.float32 = true;
        for (int c = 0; c < 3; ++c)
            sl.float32 = sl.float32 && shapes.at(sl.coords[c]).type == ScalarType::Float32;
        for (int c = 1; c < 3; ++c)
            if (*rows(shapes.at(sl.coords[c])) != info.count)
                where.fail(sl.group, "mismatched lengths: " + sl.coords[0] + " has " +
                                         std::to_string(info.count) + " rows, " + sl.coords[c] +
                                         " has " + std::to_string(*rows(shapes.at(sl.coords[c]))));
        fp.add(sl.group);
        for (const auto& [n, s] : shapes) {
            fp.add(n + ":" + scalarTypeName(s.type));
            for (hsize_t d : s.dims) fp.add(std::to_string(d));
        }

        // Everything else with one row per particle is an attribute; name_0.._k join.
        std::map<std::string, std::map<std::uint64_t, std::string>> parts;
        for (const auto& [n, s] : shapes) {
            if (n == sl.coords[0] || n == sl.coords[1] || n == sl.coords[2]) continue;
            if (s.dims.empty() || s.dims[0] != info.count || s.dims.size() > 2) {
                mWarnings.add("len:" + n, sl.group + "/" + n + " ignored: shape does not match " +
                                              std::to_string(info.count) + " particles");
                continue;
            }
            if (util::iequals(n, "id") && s.dims.size() == 1) {
                sl.id = n;
                continue;
            }
            std::string base;
            std::uint64_t index = 0;
            if (s.dims.size() == 1 && splitVectorPart(n, base, index)) {
                parts[base][index] = n;
                continue;
            }
            const int comps = s.dims.size() == 2 ? static_cast<int>(s.dims[1]) : 1;
            sl.attributes.push_back({n, comps, s.type, {n}});
        }
        for (auto& [base, members] : parts) {
            // Join only a complete run 0..k-1 (k >= 2) whose name is not also a dataset.
            bool complete = members.size() >= 2 && !shapes.count(base);
            std::uint64_t expect = 0;
            for (const auto& [idx, n] : members) complete = complete && idx == expect++;
            if (complete) {
                AttributeInfo a{base,
                                static_cast<int>(members.size()),
                                shapes.at(members.begin()->second).type,
                                {}};
                for (const auto& [idx, n] : members) a.sources.push_back(n);
                sl.attributes.push_back(std::move(a));
            } else {
                for (const auto& [idx, n] : members)
                    sl.attributes.push_back({n, 1, shapes.at(n).type, {n}});
            }
        }
        std::sort(sl.attributes.begin(), sl.attributes.end(),
                  [](const AttributeInfo& a, const AttributeInfo& b) {
                      return util::naturalLess(a.name, b.name);
                  });
        for (const AttributeInfo& a : sl.attributes) {
            info.attributeNames.push_back(a.name);
            auto it = std::find_if(mAttributes.begin(), mAttributes.end(),
                                   [&](const AttributeInfo& b) { return b.name == a.name; });
            if (it == mAttributes.end()) mAttributes.push_back(a);
        }
    }

    void readFileAttributes(const h5::Where& where) {
        for (const std::string& name : h5::attributeNames(mFile.get())) {
            if (auto s = h5::stringAttribute(mFile.get(), name)) {
                mProperties.emplace_back(name, *s);
                continue;
            }
            try {
                if (auto v = h5::numericAttribute(mFile.get(), name, "/", where)) {
                    char buf[32];
                    std::snprintf(buf, sizeof buf, "%.10g", *v);
                    mProperties.emplace_back(name, buf);
                    if (name == "SeedVolume" && *v > 0 && std::isfinite(*v))
                        mSeedVolume = *v;
                    else if (name == "SeedVolume")
                        mWarnings.add(
                            "seedvolume",
                            "file attribute SeedVolume = " + std::string(buf) +
                                " is not a positive volume: ignored (the radius rule uses "
                                "the first step's extent; give --seed-volume to set it)");
                }
            } catch (const IngestError&) {
                // Non-numeric, non-string file attributes are shown by h5dump, not here.
            }
        }
    }

    h5::Handle mFile;
    std::string mPath;
    std::vector<StepInfo> mSteps;
    std::vector<StepLayout> mLayouts;
    std::vector<AttributeInfo> mAttributes;
    std::vector<std::pair<std::string, std::string>> mProperties;
    std::optional<double> mSeedVolume;
    bool mAllIds = false;
    std::string mSignature;
    util::WarningLog mWarnings;
};

}  // namespace

bool probeH5Part(hid_t file) {
    const h5::Where where{"", std::nullopt};
    try {
        for (const std::string& name : h5::linkNames(file, "/", where))
            if (name.compare(0, kStepPrefix.size(), kStepPrefix) == 0) return true;
    } catch (const IngestError&) {
    }
    return false;
}

std::unique_ptr<Reader> openH5Part(h5::Handle file, const std::string& path, const OpenOptions&) {
    return std::make_unique<H5PartReader>(std::move(file), path);
}

template <class T>
void streamPositions(std::size_t count, StepAssembler& out,
                     const std::function<void(std::size_t, std::size_t, T*, T*, T*)>& read) {
    // One chunk of scratch per reading thread, reused across steps: fresh 24 MiB buffers per
    // step would cost more in page faults and zeroing than the read itself.
    thread_local std::vector<T> scratch;
    const std::size_t chunk = std::min(count, kChunkRows);
    if (scratch.size() < 3 * chunk) scratch.resize(3 * chunk);
    T* x = scratch.data();
    T* y = x + chunk;
    T* z = y + chunk;
    for (std::size_t first = 0; first < count; first += chunk) {
        const std::size_t n = std::min(chunk, count - first);
        read(first, n, x, y, z);
        out.positions(first, x, y, z, n);
    }
}

template <class T>
void streamPositionRows(std::size_t count, std::size_t dim, StepAssembler& out,
                        const std::function<void(std::size_t, std::size_t, T*)>& read) {
    thread_local std::vector<T> scratch;  // as above
    const std::size_t chunk = std::min(count, kChunkRows);
    if (scratch.size() < dim * chunk) scratch.resize(dim * chunk);
    for (std::size_t first = 0; first < count; first += chunk) {
        const std::size_t n = std::min(chunk, count - first);
        read(first, n, scratch.data());
        out.positionRows(first, scratch.data(), dim, n);
    }
}

template void streamPositionRows<double>(
    std::size_t, std::size_t, StepAssembler&,
    const std::function<void(std::size_t, std::size_t, double*)>&);
template void streamPositionRows<float>(
    std::size_t, std::size_t, StepAssembler&,
    const std::function<void(std::size_t, std::size_t, float*)>&);

template void streamPositions<double>(
    std::size_t, StepAssembler&,
    const std::function<void(std::size_t, std::size_t, double*, double*, double*)>&);
template void streamPositions<float>(
    std::size_t, StepAssembler&,
    const std::function<void(std::size_t, std::size_t, float*, float*, float*)>&);

}  // namespace plume::ingest
