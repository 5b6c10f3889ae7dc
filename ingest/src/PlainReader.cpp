// SPDX-License-Identifier: MIT
// The plain layout: datasets named by the user. A quantity is a "series": one dataset with
// a leading step dimension ([T][N] or [T][N][C]), one dataset shared by every step ([N] or
// [N][C]), or a group whose datasets are the steps in natural sort order.
#include <algorithm>

#include "Readers.h"
#include "Util.h"

namespace plume::ingest {

namespace {

struct Series {
    enum class Mode { Stacked, Shared, Group };
    std::string path;
    Mode mode = Mode::Shared;
    std::vector<h5::Shape> shapes;     // one (Stacked/Shared) or one per member (Group)
    std::vector<std::string> members;  // Group: full paths of the step datasets

    const h5::Shape& shapeOf(std::size_t t) const { return shapes[mode == Mode::Group ? t : 0]; }
    // Shape of one step's array (the leading T dimension removed for Stacked).
    std::vector<hsize_t> stepDims(std::size_t t) const {
        std::vector<hsize_t> d = shapeOf(t).dims;
        if (mode == Mode::Stacked) d.erase(d.begin());
        return d;
    }
    std::string object(std::size_t t) const {
        return mode == Mode::Group     ? members[t]
               : mode == Mode::Stacked ? path + "[" + std::to_string(t) + "]"
                                       : path;
    }
};

class PlainReader final : public Reader {
  public:
    PlainReader(h5::Handle file, std::string path, const PlainLayout& layout)
        : mFile(std::move(file)), mPath(std::move(path)) {
        const h5::Where where{mPath, std::nullopt};
        if (layout.positions.empty()) where.fail("", "the plain layout needs --positions PATH");
        mPositions = resolvePositions(layout.positions, where);
        const std::size_t steps = mPositions.mode == Series::Mode::Group ? mPositions.members.size()
                                  : mPositions.mode == Series::Mode::Stacked
                                      ? mPositions.shapes[0].dims[0]
                                      : 1;
        util::Fingerprint fp;
        for (std::size_t t = 0; t < steps; ++t) {
            StepInfo info;
            info.location = mPositions.object(t);
            info.time = static_cast<double>(t);
            const std::vector<hsize_t> d = mPositions.stepDims(t);
            if (d.size() != 2 || (d[1] != 3 && d[1] != 2))
                info.problem = "shape is not [N][3]";
            else
                info.count = d[0];
            fp.add(info.location + ":" + std::to_string(info.count));
            mSteps.push_back(std::move(info));
        }
        if (!layout.ids.empty()) {
            mIds = resolveSeries(layout.ids, 1, where);
            checkRows(*mIds, 1, "ids", where);
        }
        if (!layout.time.empty()) readTimes(layout.time, where);
        for (const auto& [name, objectPath] : layout.attributes) {
            if (name.empty()) where.fail(objectPath, "attribute needs a name (NAME=PATH)");
            Series s = resolveSeries(objectPath, 0, where);
            const std::vector<hsize_t> d = s.stepDims(0);
            const int comps = d.size() == 2 ? static_cast<int>(d[1]) : 1;
            checkRows(s, comps, "attribute " + name, where);
            mAttributes.push_back({name, comps, s.shapeOf(0).type, {objectPath}});
            mAttributeSeries.push_back(std::move(s));
            for (StepInfo& info : mSteps) info.attributeNames.push_back(name);
        }
        fp.add(layout.ids + "|" + layout.time);
        for (const AttributeInfo& a : mAttributes) fp.add(a.name + "=" + a.sources[0]);
        mSignature = fp.hex();
    }

    std::string layout() const override { return "plain"; }
    std::size_t stepCount() const override { return mSteps.size(); }
    const StepInfo& step(std::size_t i) const override { return mSteps.at(i); }
    std::vector<AttributeInfo> attributes() const override { return mAttributes; }
    bool hasIds() const override { return mIds.has_value(); }
    std::string layoutSignature() const override { return mSignature; }
    std::vector<std::string> files() const override { return {mPath}; }
    std::vector<std::string> warnings() const override { return mWarnings.lines(); }
    std::vector<std::pair<std::string, std::string>> properties() const override {
        return {{"positions", mPositions.path}};
    }

    void readStep(std::size_t t, const ReadRequest& request, StepAssembler& out) const override {
        const StepInfo& info = mSteps.at(t);
        const h5::Where where{mPath, t};
        if (info.problem) where.fail(info.location, *info.problem);
        const std::size_t dim = mPositions.stepDims(t)[1];
        const h5::Handle ds = openFor(mPositions, t, where);
        std::vector<double> buf;
        streamPositions<double>(
            info.count, out,
            [&](std::size_t first, std::size_t n, double* x, double* y, double* z) {
                buf.resize(n * dim);
                readRows(mPositions, ds.get(), t, first, n, dim, buf.data(), where,
                         h5::readDoubles);
                for (std::size_t i = 0; i < n; ++i) {
                    x[i] = buf[i * dim];
                    y[i] = buf[i * dim + 1];
                    z[i] = dim == 3 ? buf[i * dim + 2] : 0.0;
                }
            });
        if (request.ids && mIds) {
            std::vector<std::int64_t> ids = out.idBuffer();
            const h5::Handle ids_ds = openFor(*mIds, t, where);
            const std::size_t nonFinite =
                readRows(*mIds, ids_ds.get(), t, 0, info.count, 1, ids.data(), where, h5::readIds);
            out.ids(std::move(ids), nonFinite);
        }
        for (std::size_t a = 0; a < mAttributes.size(); ++a) {
            const AttributeInfo& attr = mAttributes[a];
            const bool wanted = request.allAttributes ||
                                std::find(request.attributes.begin(), request.attributes.end(),
                                          attr.name) != request.attributes.end();
            if (!wanted) continue;
            const std::size_t comps = static_cast<std::size_t>(attr.components);
            std::vector<float> values = out.attributeBuffer(attr.name, attr.components);
            const h5::Handle ads = openFor(mAttributeSeries[a], t, where);
            readRows(mAttributeSeries[a], ads.get(), t, 0, info.count, comps, values.data(), where,
                     h5::readFloats);
            out.attribute(attr.name, attr.components, std::move(values));
        }
        for (const std::string& name : request.attributes)
            if (std::none_of(mAttributes.begin(), mAttributes.end(),
                             [&](const AttributeInfo& a) { return a.name == name; }))
                where.fail(
                    "", "no attribute '" + name + "' (name it with --attribute " + name + "=PATH)");
    }

  private:
    Series resolvePositions(const std::string& path, const h5::Where& where) {
        Series s = resolveSeries(path, -1, where);
        return s;
    }

    // rowRank: rank of one step's array (1 for [N], 2 for [N][C]); -1: positions ([N][D] or
    // [T][N][D]); 0: attribute, rank decided by matching the step counts.
    Series resolveSeries(const std::string& path, int rowRank, const h5::Where& where) {
        Series s;
        s.path = path;
        const h5::Kind kind = h5::kindOf(mFile.get(), path, where);
        if (kind == h5::Kind::Missing) where.fail(path, "no such dataset or group");
        if (kind == h5::Kind::Other) where.fail(path, "is neither a dataset nor a group");
        if (kind == h5::Kind::Group) {
            s.mode = Series::Mode::Group;
            const h5::Handle g = h5::openGroup(mFile.get(), path, where);
            std::vector<std::string> names = h5::linkNames(g.get(), path, where);
            std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
                return util::naturalLess(a, b);
            });
            for (const std::string& n : names) {
                const std::string full = (path.back() == '/' ? path : path + "/") + n;
                if (h5::kindOf(mFile.get(), full, where) != h5::Kind::Dataset) {
                    mWarnings.add("member:" + path, full + " ignored: not a dataset");
                    continue;
                }
                const h5::Handle ds = h5::openDataset(mFile.get(), full, where);
                s.shapes.push_back(h5::shapeOf(ds.get(), full, where));
                s.members.push_back(full);
            }
            if (s.members.empty()) where.fail(path, "group holds no datasets");
            return s;
        }
        const h5::Handle ds = h5::openDataset(mFile.get(), path, where);
        s.shapes.push_back(h5::shapeOf(ds.get(), path, where));
        const std::size_t rank = s.shapes[0].dims.size();
        if (rowRank == -1) {
            if (rank != 2 && rank != 3)
                where.fail(path, "has rank " + std::to_string(rank) +
                                     ", expected [T][N][3] or [N][3] positions");
            s.mode = rank == 3 ? Series::Mode::Stacked : Series::Mode::Shared;
            return s;
        }
        const std::size_t steps = mSteps.size();
        const std::size_t n0 = mSteps.empty() ? 0 : mSteps[0].count;
        const auto& d = s.shapes[0].dims;
        if (rowRank == 0) {  // attribute: [T][N], [T][N][C], [N], [N][C]
            if (rank == 3 || (rank == 2 && d[0] == steps && d[1] == n0 && steps > 1))
                s.mode = Series::Mode::Stacked;
            else if (rank == 1 || rank == 2)
                s.mode = Series::Mode::Shared;
            else
                where.fail(path, "has rank " + std::to_string(rank) +
                                     ", expected [T][N][C], [T][N] or [N]");
        } else {
            s.mode = rank == static_cast<std::size_t>(rowRank) + 1 ? Series::Mode::Stacked
                                                                   : Series::Mode::Shared;
            if (rank != static_cast<std::size_t>(rowRank) &&
                rank != static_cast<std::size_t>(rowRank) + 1)
                where.fail(path, "has rank " + std::to_string(rank) + ", expected [T][N] or [N]");
        }
        if (s.mode == Series::Mode::Stacked && d[0] != steps)
            where.fail(path, "has " + std::to_string(d[0]) + " steps, positions have " +
                                 std::to_string(steps));
        return s;
    }

    // Every step's array must have one row per particle (and `comps` columns).
    void checkRows(const Series& s, int comps, const std::string& what, const h5::Where& where) {
        if (s.mode == Series::Mode::Group && s.members.size() != mSteps.size())
            where.fail(s.path, what + " has " + std::to_string(s.members.size()) +
                                   " step datasets, positions have " +
                                   std::to_string(mSteps.size()));
        for (std::size_t t = 0; t < mSteps.size(); ++t) {
            if (mSteps[t].problem) continue;
            const std::vector<hsize_t> d = s.stepDims(t);
            const bool ok =
                !d.empty() && d[0] == mSteps[t].count &&
                (d.size() == 1 ? comps == 1 : d.size() == 2 && d[1] == static_cast<hsize_t>(comps));
            if (!ok) {
                mSteps[t].problem = what + " (" + s.object(t) +
                                    ") does not have one row per particle (" +
                                    std::to_string(mSteps[t].count) + ")";
                mWarnings.add("rows:" + what,
                              "step " + std::to_string(t) + ": " + *mSteps[t].problem);
            }
        }
    }

    void readTimes(const std::string& path, const h5::Where& where) {
        const h5::Handle ds = h5::openDataset(mFile.get(), path, where);
        const h5::Shape shape = h5::shapeOf(ds.get(), path, where);
        if (shape.elements() != mSteps.size() || shape.dims.size() > 2)
            where.fail(path, "has " + std::to_string(shape.elements()) + " values for " +
                                 std::to_string(mSteps.size()) + " steps");
        std::vector<double> times(mSteps.size());
        std::vector<hsize_t> start(shape.dims.size(), 0);
        h5::readDoubles(ds.get(), start, shape.dims, times.data(), path, where);
        for (std::size_t t = 0; t < times.size(); ++t) {
            mSteps[t].time = times[t];
            mSteps[t].timeFromFile = true;
        }
    }

    h5::Handle openFor(const Series& s, std::size_t t, const h5::Where& where) const {
        return h5::openDataset(mFile.get(), s.mode == Series::Mode::Group ? s.members[t] : s.path,
                               where);
    }

    template <class T, class ReadFn>
    // Returns what `read` returns (readIds: the count of NaN ids). A trailing type: the body
    // comes after its uses in this class.
    static auto readRows(const Series& s, hid_t ds, std::size_t t, std::size_t first, std::size_t n,
                         std::size_t comps, T* out, const h5::Where& where, ReadFn read)
        -> decltype(read(ds, {}, {}, out, std::string(), where)) {
        const std::size_t rank = s.shapeOf(t).dims.size();
        std::vector<hsize_t> start, count;
        if (s.mode == Series::Mode::Stacked) start.push_back(t), count.push_back(1);
        start.push_back(first), count.push_back(n);
        if (rank > start.size()) start.push_back(0), count.push_back(comps);
        return read(ds, start, count, out, s.object(t), where);
    }

    h5::Handle mFile;
    std::string mPath;
    Series mPositions;
    std::optional<Series> mIds;
    std::vector<Series> mAttributeSeries;
    std::vector<StepInfo> mSteps;
    std::vector<AttributeInfo> mAttributes;
    std::string mSignature;
    util::WarningLog mWarnings;
};

}  // namespace

std::unique_ptr<Reader> openPlain(h5::Handle file, const std::string& path,
                                  const PlainLayout& layout) {
    return std::make_unique<PlainReader>(std::move(file), path, layout);
}

}  // namespace plume::ingest
