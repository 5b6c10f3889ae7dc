// SPDX-License-Identifier: MIT
// GADGET/SWIFT/AREPO snapshots: one HDF5 file per step, particles of type k in /PartType<k>
// (Coordinates (N,3), ParticleIDs, per-particle fields), the run in /Header attributes. A
// series is a folder, a pattern, or one member file (its numbered siblings join it).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <type_traits>

#include "Readers.h"
#include "Util.h"

namespace plume::ingest {

namespace {

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string typeLabel(std::size_t k) {
    static const char* const names[] = {"gas", "dark matter", "", "", "stars", "black holes"};
    const std::string name = k < 6 ? names[k] : "";
    return std::to_string(k) + (name.empty() ? "" : " " + name);
}

struct Header {
    std::vector<double> thisFile, total, massTable;  // one entry per particle type
    std::optional<double> time, redshift;
    std::optional<std::vector<double>> boxSize;
    double filesPerSnapshot = 1;
};

Header readHeader(hid_t file, const h5::Where& where) {
    if (h5::kindOf(file, "/Header", where) != h5::Kind::Group)
        where.fail("/Header", "missing: not a GADGET/SWIFT snapshot");
    const h5::Handle g = h5::openGroup(file, "/Header", where);
    Header h;
    auto array = [&](const char* name) {
        return h5::numericArrayAttribute(g.get(), name, "/Header", where)
            .value_or(std::vector<double>{});
    };
    h.thisFile = array("NumPart_ThisFile");
    h.total = array("NumPart_Total");
    const std::vector<double> high = array("NumPart_Total_HighWord");
    for (std::size_t k = 0; k < h.total.size() && k < high.size(); ++k)
        h.total[k] += high[k] * 4294967296.0;
    h.massTable = array("MassTable");
    h.time = h5::numericAttribute(g.get(), "Time", "/Header", where);
    h.redshift = h5::numericAttribute(g.get(), "Redshift", "/Header", where);
    h.boxSize = h5::numericArrayAttribute(g.get(), "BoxSize", "/Header", where);
    h.filesPerSnapshot =
        h5::numericAttribute(g.get(), "NumFilesPerSnapshot", "/Header", where).value_or(1);
    return h;
}

struct Snapshot {
    std::string file, group;  // member file, "/PartType1"
    bool float32 = false, ids = false;
    std::size_t dim = 3;
    std::vector<AttributeInfo> attributes;
    std::optional<double> constantMass;  // MassTable[k] when there is no Masses dataset
};

class PartTypeReader final : public Reader {
  public:
    PartTypeReader(h5::Handle file, const std::string& path, const series::Input& input,
                   const OpenOptions& options) {
        const h5::Where where{path, std::nullopt};
        choosePartType(file.get(), where, options.partType);
        file.reset();
        const auto pattern = series::numberedName(series::fileName(path));
        util::Fingerprint fp;
        fp.add(std::to_string(mType));
        for (const series::Member& m : series::members(input, path, pattern)) {
            scan(m.path);
            std::error_code ec;
            const auto size = std::filesystem::file_size(m.path, ec);
            fp.add(series::fileName(m.path) + ":" + std::to_string(ec ? 0 : size) + ":" +
                   std::to_string(mSteps.back().count));
        }
        mSignature = fp.hex();
        mProperties.emplace_back("files", std::to_string(mSnapshots.size()) + " (" +
                                              series::fileName(mSnapshots.front().file) + " .. " +
                                              series::fileName(mSnapshots.back().file) + ")");
        if (!hasIds())
            mWarnings.add("noids",
                          "no ParticleIDs in some steps: particles are matched by row, "
                          "but snapshots reorder particles every step");
    }

    std::string layout() const override { return "PartType"; }
    std::size_t stepCount() const override { return mSteps.size(); }
    const StepInfo& step(std::size_t i) const override { return mSteps.at(i); }
    std::vector<AttributeInfo> attributes() const override { return mAttributes; }
    bool hasIds() const override {
        for (std::size_t i = 0; i < mSteps.size(); ++i)
            if (!mSnapshots[i].ids && !mSteps[i].problem && mSteps[i].count > 0) return false;
        return !mSteps.empty();
    }
    std::vector<std::string> warnings() const override { return mWarnings.lines(); }
    std::string layoutSignature() const override { return mSignature; }
    std::vector<std::string> files() const override {
        std::vector<std::string> out;
        for (const Snapshot& s : mSnapshots) out.push_back(s.file);
        return out;
    }
    std::vector<std::pair<std::string, std::string>> properties() const override {
        return mProperties;
    }

    void readStep(std::size_t i, const ReadRequest& request, StepAssembler& out) const override {
        const StepInfo& info = mSteps.at(i);
        const Snapshot& s = mSnapshots[i];
        const h5::Where where{s.file, i};
        if (info.problem) where.fail(info.location, *info.problem);
        const auto chosen = requestedAttributes(s.attributes, request, where, info.location);
        if (info.count == 0) return;
        const h5::Handle file = h5::openFile(s.file);
        const std::string coords = s.group + "/Coordinates";
        const h5::Handle ds = h5::openDataset(file.get(), coords, where);
        // (N, dim) rows go to the offsets as they are: no split into x, y, z.
        auto read = [&](std::size_t first, std::size_t n, auto* rows) {
            using T = std::remove_pointer_t<decltype(rows)>;
            if constexpr (std::is_same_v<T, float>)
                h5::readFloats(ds.get(), {first, 0}, {n, s.dim}, rows, coords, where);
            else
                h5::readDoubles(ds.get(), {first, 0}, {n, s.dim}, rows, coords, where);
        };
        if (s.float32)
            streamPositionRows<float>(info.count, s.dim, out, read);
        else
            streamPositionRows<double>(info.count, s.dim, out, read);
        if (request.ids && s.ids) {
            std::vector<std::int64_t> ids = out.idBuffer();
            const std::string object = s.group + "/ParticleIDs";
            const h5::Handle idDs = h5::openDataset(file.get(), object, where);
            StepAssembler::IdOrder order;
            const std::size_t nonFinite = readIdChunks(
                info.count, ids.data(), order, [&](std::size_t f, std::size_t n, std::int64_t* p) {
                    return h5::readIds(idDs.get(), {f}, {n}, p, object, where);
                });
            out.ids(std::move(ids), nonFinite, &order);
        }
        for (const AttributeInfo* a : chosen) {
            std::vector<float> values = out.attributeBuffer(a->name, a->components);
            if (a->sources.empty()) {
                std::fill(values.begin(), values.end(), static_cast<float>(*s.constantMass));
            } else {
                const std::string object = s.group + "/" + a->sources[0];
                const h5::Handle ads = h5::openDataset(file.get(), object, where);
                const auto comps = static_cast<hsize_t>(a->components);
                if (comps > 1)
                    h5::readFloats(ads.get(), {0, 0}, {info.count, comps}, values.data(), object,
                                   where);
                else
                    h5::readFloats(ads.get(), {0}, {info.count}, values.data(), object, where);
            }
            out.attribute(a->name, a->components, std::move(values));
        }
    }

  private:
    // The requested type, else the first non-empty one of the first file, plus the terms
    // `plume info` shows.
    void choosePartType(hid_t file, const h5::Where& where, std::optional<int> requested) {
        const Header h = readHeader(file, where);
        std::vector<double> counts = h.total.empty() ? h.thisFile : h.total;
        if (counts.empty()) counts = groupCounts(file, where);
        std::size_t types = std::max({counts.size(), h.massTable.size(), std::size_t(6)});
        std::string listed;
        std::optional<std::size_t> firstNonEmpty;
        for (std::size_t k = 0; k < counts.size(); ++k) {
            if (counts[k] <= 0) continue;
            if (!firstNonEmpty) firstNonEmpty = k;
            listed += (listed.empty() ? "" : ", ") + typeLabel(k) + " (" + num(counts[k]) + ")";
        }
        if (requested && (*requested < 0 || std::size_t(*requested) >= types))
            where.fail("/Header", "no part type " + std::to_string(*requested) + " (types 0.." +
                                      std::to_string(types - 1) +
                                      "; non-empty: " + (listed.empty() ? "none" : listed) + ")");
        if (!requested && !firstNonEmpty)
            where.fail("/Header", "every particle type is empty (NumPart_Total/NumPart_ThisFile)");
        mType = requested ? std::size_t(*requested) : *firstNonEmpty;
        mProperties.emplace_back("part types", listed.empty() ? "none" : listed);
        mProperties.emplace_back("part type read",
                                 typeLabel(mType) + " (--part-type K for another)");
        if (h.boxSize) {
            std::string box;
            for (double v : *h.boxSize) box += (box.empty() ? "" : " x ") + num(v);
            mProperties.emplace_back("BoxSize", box);
        }
        if (!h.massTable.empty()) {
            std::string masses;
            for (double v : h.massTable) masses += (masses.empty() ? "" : ", ") + num(v);
            mProperties.emplace_back("MassTable", masses);
        }
        if (h.redshift) mProperties.emplace_back("Redshift (first file)", num(*h.redshift));
        // Looked up by name: iterating a damaged attribute table can crash HDF5 itself.
        static const char* const kUnits[] = {
            "Unit length in cgs (U_L)", "Unit mass in cgs (U_M)",
            "Unit time in cgs (U_t)",   "Unit temperature in cgs (U_T)",
            "UnitLength_in_cm",         "UnitMass_in_g",
            "UnitVelocity_in_cm_per_s", "HubbleParam"};
        std::string units;
        for (const char* group : {"/Units", "/Parameters", "/Header"}) {
            if (h5::kindOf(file, group, where) != h5::Kind::Group) continue;
            const h5::Handle g = h5::openGroup(file, group, where);
            for (const char* name : kUnits)
                if (auto v = numOrNothing(g.get(), name, where))
                    units += std::string(units.empty() ? "" : ", ") + name + " " + num(*v);
        }
        if (!units.empty()) mProperties.emplace_back("units", units);
    }

    // Without NumPart_* attributes: the rows of each PartType<k>/Coordinates.
    static std::vector<double> groupCounts(hid_t file, const h5::Where& where) {
        std::vector<double> counts;
        for (const std::string& name : h5::linkNames(file, "/", where)) {
            std::uint64_t k = 0;
            if (name.rfind("PartType", 0) != 0 || !util::parseIndex(name.substr(8), k) || k > 63)
                continue;
            try {
                const std::string coords = "/" + name + "/Coordinates";
                const h5::Handle ds = h5::openDataset(file, coords, where);
                if (counts.size() <= k) counts.resize(k + 1, 0.0);
                counts[k] = static_cast<double>(h5::shapeOf(ds.get(), coords, where).dims.at(0));
            } catch (const std::exception&) {
                // An unreadable group is reported when its steps are scanned.
            }
        }
        return counts;
    }

    static std::optional<double> numOrNothing(hid_t loc, const std::string& name,
                                              const h5::Where& where) {
        try {
            return h5::numericAttribute(loc, name, "", where);
        } catch (const IngestError&) {
            return std::nullopt;
        }
    }

    void scan(const std::string& path) {
        const std::size_t index = mSteps.size();
        StepInfo info;
        Snapshot s;
        s.file = path;
        s.group = "/PartType" + std::to_string(mType);
        info.location = series::fileName(path) + ":" + s.group;
        info.time = static_cast<double>(index);
        try {
            scanSnapshot(info, s, {path, index});
        } catch (const IngestError& e) {
            info.problem = problemText(e, info.location);
            mWarnings.add("problem", "step " + std::to_string(index) + " (" + info.location +
                                         ") cannot be read: " + *info.problem);
        }
        for (const AttributeInfo& a : s.attributes) {
            info.attributeNames.push_back(a.name);
            addAttribute(mAttributes, a);
        }
        mSteps.push_back(std::move(info));
        mSnapshots.push_back(std::move(s));
    }

    void scanSnapshot(StepInfo& info, Snapshot& s, const h5::Where& where) {
        const h5::Handle file = h5::openFile(s.file);
        const Header h = readHeader(file.get(), where);
        if (h.filesPerSnapshot > 1)
            where.fail("/Header", "this snapshot is split over " + num(h.filesPerSnapshot) +
                                      " files (NumFilesPerSnapshot); multi-file snapshots are not "
                                      "supported: join them into one file per step");
        if (h.time) {
            info.time = *h.time;
            info.timeFromFile = true;
        } else {
            mWarnings.add("notime", s.file + ": no Header/Time: the step index stands in");
        }
        const double declared =
            mType < h.thisFile.size() ? h.thisFile[mType] : -1.0;  // -1: not said
        if (h5::kindOf(file.get(), s.group, where) == h5::Kind::Missing) {
            if (declared > 0)
                where.fail(s.group, "missing, but NumPart_ThisFile declares " + num(declared) +
                                        " particles of this type");
            return;  // no particles of this type in this step
        }
        const h5::Handle g = h5::openGroup(file.get(), s.group, where);
        const std::string coords = s.group + "/Coordinates";
        if (h5::kindOf(file.get(), coords, where) == h5::Kind::Missing)
            where.fail(s.group, "missing coordinates (no Coordinates dataset)");
        const h5::Handle cds = h5::openDataset(file.get(), coords, where);
        const h5::Shape shape = h5::shapeOf(cds.get(), coords, where);
        if (shape.dims.size() != 2 || (shape.dims[1] != 3 && shape.dims[1] != 2))
            where.fail(coords, "has shape of rank " + std::to_string(shape.dims.size()) +
                                   ", expected (N,3)");
        info.count = shape.dims[0];
        s.dim = shape.dims[1];
        s.float32 = shape.type == ScalarType::Float32;
        if (declared >= 0 && declared != static_cast<double>(info.count))
            where.fail(s.group, "mismatched lengths: NumPart_ThisFile declares " + num(declared) +
                                    ", Coordinates has " + std::to_string(info.count) + " rows");
        bool masses = false;
        for (const std::string& name : h5::linkNames(g.get(), s.group, where)) {
            if (name == "Coordinates") continue;
            const std::string object = s.group + "/" + name;
            try {
                if (h5::kindOf(file.get(), object, where) != h5::Kind::Dataset) continue;
                const h5::Handle ds = h5::openDataset(file.get(), object, where);
                const h5::Shape a = h5::shapeOf(ds.get(), object, where);
                if (a.dims.empty() || a.dims[0] != info.count || a.dims.size() > 2)
                    where.fail(object, "does not have one row per particle (" +
                                           std::to_string(info.count) + ")");
                if (name == "ParticleIDs") {
                    s.ids = a.dims.size() == 1;
                    continue;
                }
                masses = masses || name == "Masses";
                const int comps = a.dims.size() == 2 ? static_cast<int>(a.dims[1]) : 1;
                s.attributes.push_back({name, comps, a.type, {name}});
            } catch (const IngestError& e) {
                mWarnings.add("skip:" + name, std::string(e.what()) + "; skipped");
            }
        }
        if (!masses && mType < h.massTable.size() && h.massTable[mType] > 0) {
            s.constantMass = h.massTable[mType];  // one mass for the whole type
            s.attributes.push_back({"Masses", 1, ScalarType::Float64, {}});
        }
    }

    std::size_t mType = 0;
    std::vector<StepInfo> mSteps;
    std::vector<Snapshot> mSnapshots;
    std::vector<AttributeInfo> mAttributes;
    std::vector<std::pair<std::string, std::string>> mProperties;
    std::string mSignature;
    util::WarningLog mWarnings;
};

}  // namespace

bool probePartType(hid_t file) {
    const h5::Where where{"", std::nullopt};
    try {
        if (h5::kindOf(file, "/Header", where) != h5::Kind::Group) return false;
        for (const std::string& name : h5::linkNames(file, "/", where))
            if (name.rfind("PartType", 0) == 0) return true;
        const h5::Handle g = h5::openGroup(file, "/Header", where);
        return H5Aexists(g.get(), "NumPart_ThisFile") > 0;
    } catch (const IngestError&) {
        return false;
    }
}

std::unique_ptr<Reader> openPartType(h5::Handle file, const std::string& path,
                                     const series::Input& input, const OpenOptions& options) {
    return std::make_unique<PartTypeReader>(std::move(file), path, input, options);
}

}  // namespace plume::ingest
