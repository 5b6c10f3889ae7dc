// SPDX-License-Identifier: MIT
// H5MD 1.0/1.1: /particles/<group>/position as value[T][N][D] (D = 2 or 3) with step and time,
// other time-dependent elements (velocity, species, energies...) as attributes, image to
// unwrap with the box, and id/value whose fill value marks rows that are not particles.
#include <algorithm>
#include <type_traits>

#include "H5mdElements.h"

namespace plume::ingest {

namespace {

struct Attribute {
    AttributeInfo info;
    h5md::Element element;
    std::vector<std::int64_t> frameOf;  // per step; -1: not in that step
};

class H5mdReader final : public Reader {
  public:
    H5mdReader(h5::Handle file, std::string path, const OpenOptions& options)
        : mFile(std::move(file)), mPath(std::move(path)), mMaxReadBytes(options.maxReadBytes) {
        const h5::Where where{mPath, std::nullopt};
        readHeader(where);
        std::string have;
        for (const std::string& g : members("/particles", where)) {
            if (h5::kindOf(mFile.get(), "/particles/" + g + "/position", where) ==
                h5::Kind::Missing)
                continue;
            mGroups.push_back(g);
            have += (have.empty() ? "" : ", ") + g;
        }
        if (mGroups.empty()) where.fail("/particles", "no particle group with a position element");
        mGroup = options.group.empty() ? mGroups.front() : options.group;
        if (std::find(mGroups.begin(), mGroups.end(), mGroup) == mGroups.end())
            where.fail("/particles",
                       "no particle group '" + mGroup + "' (the file has: " + have + ")");
        scanGroup("/particles/" + mGroup, where);
    }

    std::string layout() const override { return "H5MD"; }
    std::size_t stepCount() const override { return mSteps.size(); }
    const StepInfo& step(std::size_t i) const override { return mSteps.at(i); }
    std::vector<AttributeInfo> attributes() const override {
        std::vector<AttributeInfo> out;
        for (const Attribute& a : mAttributes) out.push_back(a.info);
        return out;
    }
    bool hasIds() const override {
        return mId && std::none_of(mIdFrames.begin(), mIdFrames.end(),
                                   [](std::int64_t f) { return f < 0; });
    }
    std::vector<std::string> warnings() const override { return mWarnings.lines(); }
    std::string layoutSignature() const override { return mSignature; }
    std::vector<std::string> files() const override { return {mPath}; }
    std::vector<std::pair<std::string, std::string>> properties() const override {
        return mProperties;
    }

    void readStep(std::size_t i, const ReadRequest& request, StepAssembler& out) const override {
        const StepInfo& info = mSteps.at(i);
        const h5::Where where{mPath, i};
        if (info.problem) where.fail(info.location, *info.problem);
        const std::size_t rows = mPosition.rows();
        // With a fill value, the id row says which rows are particles (`valid`, raw indices).
        std::vector<std::int64_t> rawIds;
        std::vector<std::size_t> valid;
        const bool haveIds = mId && mIdFrames[i] >= 0;
        const bool masked = haveIds && mFill;
        if (masked) {
            rawIds.resize(rows);
            const h5::Handle ds = h5::openDataset(mFile.get(), mId->value, where);
            h5md::readRows(ds.get(), *mId, frame(mIdFrames, i), 0, rows, rawIds.data(), where,
                           h5::readIds);
            for (std::size_t r = 0; r < rows; ++r)
                if (rawIds[r] != *mFill) valid.push_back(r);
            if (valid.size() != info.count)
                where.fail(mId->value, "now marks " + std::to_string(valid.size()) +
                                           " particles, " + std::to_string(info.count) +
                                           " when the file was opened (changed since?)");
        }
        const std::int64_t boxFrame = mBox && !mBox->edges.empty() ? mBox->frameOf[i] : -1;
        const bool unwrap = mImage && mImageFrames[i] >= 0 && boxFrame >= 0;
        if (mImage && !unwrap)
            out.warn(mPath + " (step " + std::to_string(i) +
                     "): no image or box edges for this step: positions are left wrapped");
        const h5::Handle posDs = h5::openDataset(mFile.get(), mPosition.value, where);
        const h5::Handle imgDs =
            unwrap ? h5::openDataset(mFile.get(), mImage->value, where) : h5::Handle();
        const std::size_t dim = mPosition.width();
        auto read = [&](std::size_t first, std::size_t n, auto* x, auto* y, auto* z) {
            using T = std::remove_pointer_t<decltype(x)>;
            thread_local std::vector<T> buf;  // kept per thread: fresh pages cost more than reads
            thread_local std::vector<double> img;
            const std::size_t r0 = masked ? valid[first] : first;
            const std::size_t r1 = masked ? valid[first + n - 1] + 1 : first + n;
            std::size_t k = 0;                          // output rows written
            for (std::size_t r = r0; r < r1; r += n) {  // raw rows, at most n at a time
                const std::size_t m = std::min(n, r1 - r);
                buf.resize(m * dim);
                if constexpr (std::is_same_v<T, float>)
                    h5md::readRows(posDs.get(), mPosition, i, r, m, buf.data(), where,
                                   h5::readFloats);
                else
                    h5md::readRows(posDs.get(), mPosition, i, r, m, buf.data(), where,
                                   h5::readDoubles);
                if constexpr (std::is_same_v<T, double>)
                    if (unwrap) {
                        img.resize(m * dim);
                        h5md::readRows(imgDs.get(), *mImage, frame(mImageFrames, i), r, m,
                                       img.data(), where, h5::readDoubles);
                        unwrapRows(buf.data(), img.data(), m, dim,
                                   mBox->edges[std::size_t(boxFrame)]);
                    }
                if (!masked) {
                    splitRows(buf.data(), m, dim, x + k, y + k, z + k);
                    k += m;
                    continue;
                }
                for (std::size_t q = 0; q < m; ++q) {
                    if (k == n || valid[first + k] != r + q) continue;
                    const T* p = buf.data() + q * dim;
                    x[k] = p[0], y[k] = p[1], z[k] = dim == 3 ? p[2] : T(0);
                    ++k;
                }
            }
        };
        // Unmasked (every row a particle): the [N][dim] rows go to the offsets as they are.
        auto readRows = [&](std::size_t first, std::size_t n, auto* dst) {
            using T = std::remove_pointer_t<decltype(dst)>;
            if constexpr (std::is_same_v<T, float>) {
                h5md::readRows(posDs.get(), mPosition, i, first, n, dst, where, h5::readFloats);
            } else {
                h5md::readRows(posDs.get(), mPosition, i, first, n, dst, where, h5::readDoubles);
                if (unwrap) {
                    thread_local std::vector<double> img;
                    img.resize(n * dim);
                    h5md::readRows(imgDs.get(), *mImage, frame(mImageFrames, i), first, n,
                                   img.data(), where, h5::readDoubles);
                    unwrapRows(dst, img.data(), n, dim, mBox->edges[std::size_t(boxFrame)]);
                }
            }
        };
        const bool float32 = mPosition.shape.type == ScalarType::Float32 && !unwrap;
        if (!masked && (dim == 2 || dim == 3)) {
            if (float32)
                streamPositionRows<float>(info.count, dim, out, readRows);
            else
                streamPositionRows<double>(info.count, dim, out, readRows);
        } else if (float32) {
            streamPositions<float>(info.count, out, read);
        } else {
            streamPositions<double>(info.count, out, read);
        }
        if (request.ids && haveIds) {
            std::vector<std::int64_t> ids = out.idBuffer();
            std::size_t nonFinite = 0;
            StepAssembler::IdOrder order;
            if (masked) {
                for (std::size_t k = 0; k < valid.size(); ++k) ids[k] = rawIds[valid[k]];
            } else {
                const h5::Handle ds = h5::openDataset(mFile.get(), mId->value, where);
                nonFinite = readIdChunks(
                    rows, ids.data(), order, [&](std::size_t f, std::size_t n, std::int64_t* p) {
                        return h5md::readRows(ds.get(), *mId, frame(mIdFrames, i), f, n, p, where,
                                              h5::readIds);
                    });
            }
            out.ids(std::move(ids), nonFinite, masked ? nullptr : &order);
        }
        std::vector<AttributeInfo> available;
        std::vector<const Attribute*> present;
        for (const Attribute& a : mAttributes)
            if (a.frameOf[i] >= 0) available.push_back(a.info), present.push_back(&a);
        std::vector<float> raw;
        for (const AttributeInfo* ai :
             requestedAttributes(available, request, where, info.location)) {
            const Attribute& a = *present[static_cast<std::size_t>(ai - available.data())];
            const std::size_t w = a.element.width();
            std::vector<float> values = out.attributeBuffer(ai->name, ai->components);
            const h5::Handle ds = h5::openDataset(mFile.get(), a.element.value, where);
            if (!masked) {
                h5md::readRows(ds.get(), a.element, frame(a.frameOf, i), 0, rows, values.data(),
                               where, h5::readFloats);
            } else {  // every row, then the particles' ones
                raw.resize(rows * w);
                h5md::readRows(ds.get(), a.element, frame(a.frameOf, i), 0, rows, raw.data(), where,
                               h5::readFloats);
                for (std::size_t k = 0; k < valid.size(); ++k)
                    std::copy_n(raw.data() + valid[k] * w, w, values.data() + k * w);
            }
            out.attribute(ai->name, ai->components, std::move(values));
        }
    }

  private:
    static std::size_t frame(const std::vector<std::int64_t>& frames, std::size_t i) {
        return static_cast<std::size_t>(frames[i]);
    }

    // Unwrapped = wrapped + sum over k of image_k * (edge vector k).
    static void unwrapRows(double* p, const double* image, std::size_t m, std::size_t dim,
                           const std::array<double, 9>& edges) {
        for (std::size_t q = 0; q < m; ++q)
            for (std::size_t k = 0; k < dim; ++k) {
                const double n = image[q * dim + k];
                if (n != 0.0)
                    for (std::size_t a = 0; a < dim; ++a) p[q * dim + a] += n * edges[k * 3 + a];
            }
    }

    std::vector<std::string> members(const std::string& group, const h5::Where& where) const {
        return h5::linkNames(h5::openGroup(mFile.get(), group, where).get(), group, where);
    }

    void readHeader(const h5::Where& where) {
        if (h5::kindOf(mFile.get(), "/h5md", where) != h5::Kind::Group) {
            mWarnings.add("noh5md", "no /h5md group (not declared H5MD): read as H5MD anyway");
            return;
        }
        const h5::Handle header = h5::openGroup(mFile.get(), "/h5md", where);
        const hid_t h = header.get();
        if (auto v = h5::numericArrayAttribute(h, "version", "/h5md", where); v && v->size() == 2)
            mProperties.emplace_back(
                "H5MD", std::to_string(int((*v)[0])) + "." + std::to_string(int((*v)[1])));
        // H5MD keeps creator and author in subgroups; some writers put them on /h5md itself.
        for (const char* who : {"creator", "author"}) {
            std::string text = h5::fixedStringAttribute(h, who).value_or("");
            const std::string sub = std::string("/h5md/") + who;
            if (h5::kindOf(mFile.get(), sub, where) == h5::Kind::Group) {
                const h5::Handle g = h5::openGroup(mFile.get(), sub, where);
                text = h5::fixedStringAttribute(g.get(), "name").value_or("");
                if (auto v = h5::fixedStringAttribute(g.get(), "version")) text += " " + *v;
            }
            if (!text.empty()) mProperties.emplace_back(who, text);
        }
    }

    void scanGroup(const std::string& group, const h5::Where& where);

    h5::Handle mFile;
    std::string mPath, mGroup, mSignature;
    std::size_t mMaxReadBytes;
    std::vector<std::string> mGroups;
    h5md::Element mPosition;
    std::optional<h5md::Element> mId, mImage;
    std::optional<std::int64_t> mFill;
    std::vector<std::int64_t> mIdFrames, mImageFrames;
    std::optional<h5md::Box> mBox;
    std::vector<Attribute> mAttributes;
    std::vector<StepInfo> mSteps;
    std::vector<std::pair<std::string, std::string>> mProperties;
    util::WarningLog mWarnings;
};

void H5mdReader::scanGroup(const std::string& group, const h5::Where& where) {
    mPosition = h5md::scanElement(mFile.get(), group + "/position", where, mWarnings);
    const std::size_t rank = mPosition.shape.dims.size();
    if (rank != (mPosition.timeDependent ? 3u : 2u))
        where.fail(mPosition.value, "has rank " + std::to_string(rank) +
                                        ", expected positions [T][N][D] (or [N][D])");
    const std::size_t dim = mPosition.shape.dims.back(), rows = mPosition.rows();
    if (dim != 2 && dim != 3)
        where.fail(mPosition.value, "has D = " + std::to_string(dim) + ", expected 2 or 3");
    if (mPosition.timeDependent && !mPosition.steps)
        mWarnings.add("nostep", group + "/position has no step");
    if (mPosition.timeDependent && !mPosition.times)
        mWarnings.add("notime", group + "/position has no time: the frame index stands in");
    util::Fingerprint fp;
    auto describe = [](const h5md::Element& e) {
        std::string s = e.value + ":" + scalarTypeName(e.shape.type);
        for (hsize_t d : e.shape.dims) s += ":" + std::to_string(d);
        return s;
    };
    fp.add(describe(mPosition));
    // id and image are optional; a malformed one is ignored with a warning, not fatal.
    auto optional = [&](const char* name, std::size_t width) -> std::optional<h5md::Element> {
        const std::string path = group + "/" + name;
        if (h5::kindOf(mFile.get(), path, where) == h5::Kind::Missing) return std::nullopt;
        try {
            h5md::Element e = h5md::scanElement(mFile.get(), path, where, mWarnings);
            if (e.rows() != rows || e.width() != width)
                where.fail(e.value, "does not have one row of " + std::to_string(width) +
                                        " per particle (" + std::to_string(rows) + ")");
            fp.add(describe(e));
            return e;
        } catch (const IngestError& e) {
            mWarnings.add(std::string("bad:") + name, std::string(e.what()) + "; ignored");
            return std::nullopt;
        }
    };
    mId = optional("id", 1);
    mImage = optional("image", dim);
    if (mId) {
        mIdFrames = h5md::matchFrames(mPosition, *mId);
        const h5::Handle ds = h5::openDataset(mFile.get(), mId->value, where);
        mFill = h5::userFillValue(ds.get(), mId->value, where);
    }
    if (mImage) mImageFrames = h5md::matchFrames(mPosition, *mImage);
    try {
        mBox = h5md::scanBox(mFile.get(), group, mPosition, where, mWarnings);
    } catch (const IngestError& e) {
        mWarnings.add("badbox", std::string(e.what()) + "; the box is ignored");
    }
    if (mImage && (!mBox || mBox->edges.empty()))
        mWarnings.add("nobox", group + "/image without box edges: positions stay wrapped");

    for (const std::string& name : members(group, where)) {
        if (name == "position" || name == "image" || name == "id" || name == "box") continue;
        try {
            h5md::Element e = h5md::scanElement(mFile.get(), group + "/" + name, where, mWarnings);
            if (e.rows() != rows)
                where.fail(e.value, "has " + std::to_string(e.rows()) + " rows, position has " +
                                        std::to_string(rows));
            if (e.shape.dims.size() > (e.timeDependent ? 3u : 2u))
                where.fail(e.value, "has more than one dimension per particle");
            fp.add(describe(e));
            AttributeInfo info{name, static_cast<int>(e.width()), e.shape.type, {e.value}};
            mAttributes.push_back({std::move(info), e, h5md::matchFrames(mPosition, e)});
        } catch (const IngestError& e) {
            mWarnings.add("skip:" + name, std::string(e.what()) + "; skipped");
        }
    }

    // Counting particles under a fill value reads each frame's ids: the read cap applies.
    const bool countable = !mFill || double(rows) * sizeof(std::int64_t) <= double(mMaxReadBytes);
    std::vector<std::int64_t> ids(mFill && countable ? rows : 0);
    for (std::size_t i = 0; i < mPosition.frames; ++i) {
        StepInfo info;
        info.location =
            mPosition.value + (mPosition.timeDependent ? "[" + std::to_string(i) + "]" : "");
        info.time = mPosition.times ? (*mPosition.times)[i] : static_cast<double>(i);
        info.timeFromFile = mPosition.times.has_value();
        info.count = rows;
        if (!countable)
            info.problem = "its " + std::to_string(rows) +
                           " ids (to count the particles among "
                           "fill values) exceed the read cap (raise it with --max-read SIZE)";
        if (mFill && countable &&
            mIdFrames[i] >= 0) {  // rows holding the fill value are not particles
            const h5::Where at{mPath, i};
            try {
                const h5::Handle ds = h5::openDataset(mFile.get(), mId->value, at);
                h5md::readRows(ds.get(), *mId, frame(mIdFrames, i), 0, rows, ids.data(), at,
                               h5::readIds);
                info.count = static_cast<std::size_t>(std::count_if(
                    ids.begin(), ids.end(), [&](std::int64_t v) { return v != *mFill; }));
            } catch (const IngestError& e) {
                info.problem = problemText(e, info.location);
            }
        }
        for (const Attribute& a : mAttributes)
            if (a.frameOf[i] >= 0) info.attributeNames.push_back(a.info.name);
        mSteps.push_back(std::move(info));
    }
    mSignature = fp.hex();

    std::string groups;
    util::WarningLog others;  // the other groups' quirks are theirs, not this read's
    for (const std::string& g : mGroups) {
        std::string n = std::to_string(rows);
        try {
            if (g != mGroup)
                n = std::to_string(
                    h5md::scanElement(mFile.get(), "/particles/" + g + "/position", where, others)
                        .rows());
        } catch (const IngestError&) {
            n = "?";
        }
        groups += (groups.empty() ? "" : ", ") + g + " (" + n + ")";
    }
    mProperties.emplace_back("particle groups", groups);
    mProperties.emplace_back("group read",
                             mGroup + (mGroups.size() > 1 ? " (--group NAME for another)" : ""));
    std::string dims;
    for (hsize_t d : mPosition.shape.dims) dims += (dims.empty() ? "" : " x ") + std::to_string(d);
    mProperties.emplace_back("position", std::string(scalarTypeName(mPosition.shape.type)) + " [" +
                                             dims + "]" +
                                             (mPosition.unit.empty() ? "" : ", " + mPosition.unit));
    mProperties.emplace_back("box", mBox ? mBox->describe() : "none");
    if (mImage)
        mProperties.emplace_back("image", mBox && !mBox->edges.empty()
                                              ? "positions unwrapped: position + image · edges"
                                              : "present, but no box edges: positions wrapped");
    if (mFill)
        mProperties.emplace_back("id fill value",
                                 std::to_string(*mFill) + " (rows holding it are not particles)");
}

}  // namespace

bool probeH5md(hid_t file) {
    const h5::Where where{"", std::nullopt};
    try {
        if (h5::kindOf(file, "/particles", where) != h5::Kind::Group) return false;
        if (h5::kindOf(file, "/h5md", where) == h5::Kind::Group) return true;
        // Some writers omit /h5md; a particle group with a position element is enough.
        const h5::Handle g = h5::openGroup(file, "/particles", where);
        for (const std::string& name : h5::linkNames(g.get(), "/particles", where))
            if (h5::kindOf(file, "/particles/" + name + "/position", where) != h5::Kind::Missing)
                return true;
    } catch (const IngestError&) {
    }
    return false;
}

std::unique_ptr<Reader> openH5md(h5::Handle file, const std::string& path,
                                 const OpenOptions& options) {
    return std::make_unique<H5mdReader>(std::move(file), path, options);
}

}  // namespace plume::ingest
