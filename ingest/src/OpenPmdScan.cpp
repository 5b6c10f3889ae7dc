// SPDX-License-Identifier: MIT
#include "OpenPmdScan.h"

#include "RowKernels.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

namespace plume::ingest::openpmd {

namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

// Integer-named children of `group` ("/data"), in numeric order.
std::vector<IterationRef> numberedGroups(hid_t file, const std::string& group,
                                         const h5::Where& where, util::WarningLog& log) {
    std::vector<IterationRef> out;
    const h5::Handle g = h5::openGroup(file, group, where);
    for (const std::string& name : h5::linkNames(g.get(), group, where)) {
        std::uint64_t n = 0;
        if (util::parseIndex(name, n))
            out.push_back({n, group + "/" + name + "/"});
        else
            log.add("itername", group + "/" + name + " ignored: not an iteration number");
    }
    std::sort(out.begin(), out.end(),
              [](const IterationRef& a, const IterationRef& b) { return a.number < b.number; });
    return out;
}

}  // namespace

Root readRoot(hid_t file, const h5::Where& where) {
    Root r;
    r.version = h5::stringAttribute(file, "openPMD").value_or("");
    r.major = r.version.empty() ? 0 : r.version.front() - '0';
    if (r.major != 1 && r.major != 2)
        where.fail("/", "openPMD version '" + r.version +
                            "' is not supported (1.0, 1.1 and the 2.0 draft are)");
    r.encoding = h5::stringAttribute(file, "iterationEncoding").value_or("groupBased");
    if (r.encoding != "groupBased" && r.encoding != "fileBased" && r.encoding != "variableBased")
        where.fail("/", "iterationEncoding '" + r.encoding + "' is not one openPMD defines");
    r.basePath = h5::stringAttribute(file, "basePath")
                     .value_or(r.encoding == "variableBased" ? "/data/" : "/data/%T/");
    r.iterationFormat = h5::stringAttribute(file, "iterationFormat").value_or("");
    const auto particles = h5::stringAttribute(file, "particlesPath");
    if (!particles)
        where.fail("/", "no particlesPath attribute: the file declares no particle records");
    r.particlesPath = *particles;
    if (r.particlesPath.empty() || r.particlesPath.back() != '/') r.particlesPath += '/';
    for (const char* key : {"software", "softwareVersion", "author", "date", "comment"})
        if (auto v = h5::stringAttribute(file, key)) r.about.emplace_back(key, *v);
    return r;
}

std::vector<IterationRef> groupIterations(hid_t file, const Root& root, const h5::Where& where,
                                          util::WarningLog& log) {
    const auto t = root.basePath.find("%T");
    if (root.encoding == "variableBased" || t == std::string::npos) {
        // One iteration at the base path; `snapshot` (2.0) gives its number when present.
        IterationRef ref{0, root.basePath};
        const std::string snapshot = root.basePath + "snapshot";
        if (h5::kindOf(file, snapshot, where) == h5::Kind::Dataset) {
            const h5::Handle ds = h5::openDataset(file, snapshot, where);
            if (h5::shapeOf(ds.get(), snapshot, where).elements() == 1) {
                double n = 0;
                h5::readDoubles(ds.get(), {}, {}, &n, snapshot, where);
                ref.number = n >= 0 ? static_cast<std::uint64_t>(n) : 0;
            }
        }
        return {ref};
    }
    std::string parent = root.basePath.substr(0, t);
    if (parent.size() > 1 && parent.back() == '/') parent.pop_back();
    return numberedGroups(file, parent, where, log);
}

IterationRef memberIteration(hid_t file, const Root& root, std::optional<std::uint64_t> number,
                             const h5::Where& where, util::WarningLog& log) {
    const auto enc = h5::stringAttribute(file, "iterationEncoding");
    if (enc && *enc != "fileBased")
        log.add("memberenc", where.file + " says iterationEncoding " + *enc +
                                 " inside a fileBased series; read as one member");
    const std::vector<IterationRef> found = groupIterations(file, root, where, log);
    for (const IterationRef& ref : found)
        if (number && ref.number == *number) return ref;
    if (found.size() == 1) return found.front();
    std::string have;
    for (const IterationRef& ref : found) have += (have.empty() ? "" : ", ") + ref.group;
    where.fail("/", found.empty() ? "holds no iteration group"
                                  : "holds iterations " + have + ", none matching its file name");
}

Scanner::Scanner(Root root, std::string requested, util::WarningLog& log)
    : mRoot(std::move(root)), mSpecies(std::move(requested)), mLog(log) {}

Component Scanner::component(hid_t file, const std::string& path, const h5::Where& where) {
    Component c;
    c.path = path;
    h5::Handle obj;
    switch (h5::kindOf(file, path, where)) {
        case h5::Kind::Missing:
            where.fail(path, "no such record component");
        case h5::Kind::Other:
            where.fail(path, "is neither a dataset nor a constant record");
        case h5::Kind::Group: {
            obj = h5::openGroup(file, path, where);
            const auto value = h5::numericAttribute(obj.get(), "value", path, where);
            if (!value)
                where.fail(path,
                           "is a group where a dataset or a constant record (attributes "
                           "value and shape) was expected");
            const auto shape = h5::numericArrayAttribute(obj.get(), "shape", path, where);
            if (!shape || shape->size() != 1 || !(shape->front() >= 0))
                where.fail(path, "is a constant record without a 1-D 'shape' attribute");
            c.constant = true;
            c.value = *value;
            c.rows = static_cast<std::size_t>(shape->front());
            break;
        }
        case h5::Kind::Dataset: {
            obj = h5::openDataset(file, path, where);
            const h5::Shape s = h5::shapeOf(obj.get(), path, where);
            if (s.dims.size() != 1)
                where.fail(path, "has rank " + std::to_string(s.dims.size()) +
                                     ", expected a 1-D dataset (one value per particle)");
            c.rows = s.dims[0];
            c.type = s.type;
            break;
        }
    }
    if (auto u = h5::numericAttribute(obj.get(), "unitSI", path, where)) {
        c.unitSI = *u;
        // Kept as written (the file may mean it), but every value becomes 0 or NaN.
        if (*u == 0.0 || !std::isfinite(*u))
            mLog.add("badunit:" + path, path + " has unitSI " + num(*u) +
                                            ": every value times it is " +
                                            (*u == 0.0        ? "0"
                                             : std::isnan(*u) ? "NaN (such positions are dropped)"
                                                              : "infinite or NaN") +
                                            " (a damaged or unfinished record?)");
    } else if (mRoot.major < 2)  // recommended, not required, from 2.0 on
        mLog.add("unitSI", path + " has no unitSI (openPMD 1.x requires one): 1 assumed");
    return c;
}

void Scanner::scanIteration(hid_t file, const IterationRef& ref, const h5::Where& where,
                            StepInfo& info, Layout& l) {
    const h5::Handle it = h5::openGroup(file, ref.group, where);
    try {  // a bad time costs the time, not the iteration's particles
        if (auto t = h5::numericAttribute(it.get(), "time", ref.group, where)) {
            const auto unit = h5::numericAttribute(it.get(), "timeUnitSI", ref.group, where);
            if (unit && !mTimeUnitSI) mTimeUnitSI = *unit;
            info.time = *t * unit.value_or(1.0);
            info.timeFromFile = true;
        } else {
            mLog.add("notime", ref.group + " has no time attribute: the step index stands in");
        }
    } catch (const IngestError& e) {
        mLog.add("badtime", std::string(e.what()) + ": the step index stands in for the time");
    }
    const std::string particles = ref.group + mRoot.particlesPath;
    std::vector<std::string> here;
    if (h5::kindOf(file, particles, where) == h5::Kind::Group) {
        const h5::Handle g = h5::openGroup(file, particles, where);
        here = h5::linkNames(g.get(), particles, where);
    }
    for (const std::string& s : here)
        if (std::find(mAllSpecies.begin(), mAllSpecies.end(), s) == mAllSpecies.end())
            mAllSpecies.push_back(s);
    if (mSpecies.empty() && !here.empty()) mSpecies = here.front();
    if (mSpeciesCounts.empty() && !here.empty()) {
        for (const std::string& s : here) {
            std::string n = "?";
            try {
                n = std::to_string(component(file, particles + s + "/position/x", where).rows);
            } catch (const IngestError&) {
            }
            mSpeciesCounts += (mSpeciesCounts.empty() ? "" : ", ") + s + " (" + n + ")";
        }
    }
    l.species = particles + mSpecies;
    if (std::find(here.begin(), here.end(), mSpecies) == here.end()) {
        mLog.add("absent",
                 "species '" + mSpecies + "' is absent from " + ref.group + ": an empty step");
        return;
    }
    const h5::Handle species = h5::openGroup(file, l.species, where);
    scanRecords(file, h5::linkNames(species.get(), l.species, where), where, info, l);
    if (!mFirst) mFirst = l;
}

void Scanner::scanRecords(hid_t file, const std::vector<std::string>& names, const h5::Where& where,
                          StepInfo& info, Layout& l) {
    const std::string base = l.species + "/";
    auto vectorRecord = [&](const std::string& name, std::optional<Component>* axes) {
        const std::string path = base + name;
        if (h5::kindOf(file, path, where) != h5::Kind::Group)
            where.fail(path, "is not a group of x, y, z components");
        const h5::Handle g = h5::openGroup(file, path, where);
        for (const std::string& c : h5::linkNames(g.get(), path, where)) {
            const auto axis = std::find(std::begin(kAxes), std::end(kAxes), c) - std::begin(kAxes);
            if (axis == 3)
                where.fail(path + "/" + c, "only Cartesian components x, y, z can be read");
            axes[axis] = component(file, path + "/" + c, where);
        }
    };
    if (std::find(names.begin(), names.end(), "position") == names.end())
        where.fail(l.species, "missing coordinates (no position record)");
    vectorRecord("position", l.position);
    if (std::find(names.begin(), names.end(), "positionOffset") != names.end())
        vectorRecord("positionOffset", l.offset);
    else
        mLog.add("nooffset", l.species + " has no positionOffset record: taken as 0");
    const Component* first = nullptr;
    for (auto* set : {l.position, l.offset})
        for (int a = 0; a < 3; ++a) {
            if (!set[a]) continue;
            if (!first) first = &*set[a];
            if (set[a]->rows != first->rows)
                where.fail(l.species, "mismatched lengths: " + first->path + " has " +
                                          std::to_string(first->rows) + " rows, " + set[a]->path +
                                          " has " + std::to_string(set[a]->rows));
        }
    if (!first) where.fail(base + "position", "missing coordinates (no x, y or z component)");
    info.count = first->rows;
    l.float32 = true;
    for (int a = 0; a < 3; ++a) {
        const auto& p = l.position[a];
        const auto& o = l.offset[a];
        l.float32 = l.float32 &&
                    (!p || (!p->constant && p->type == ScalarType::Float32 && p->unitSI == 1.0)) &&
                    (!o || (o->constant && o->value == 0.0));
    }
    for (const std::string& name : names) {
        if (name == "position" || name == "positionOffset" || name == "particlePatches") continue;
        try {
            std::vector<Component> comps;
            const std::string path = base + name;
            const bool group = h5::kindOf(file, path, where) == h5::Kind::Group;
            const h5::Handle g = group ? h5::openGroup(file, path, where) : h5::Handle();
            if (group && !h5::numericAttribute(g.get(), "value", path, where)) {
                std::vector<std::string> parts = h5::linkNames(g.get(), path, where);
                std::sort(parts.begin(), parts.end(),
                          [](const std::string& a, const std::string& b) {
                              return util::naturalLess(a, b);
                          });
                for (const std::string& c : parts)
                    comps.push_back(component(file, path + "/" + c, where));
            } else {
                comps.push_back(component(file, path, where));
            }
            for (const Component& c : comps)
                if (c.rows != info.count)
                    where.fail(c.path, "has " + std::to_string(c.rows) + " rows for " +
                                           std::to_string(info.count) + " particles");
            if (comps.empty()) where.fail(path, "record without components");
            if (name == "id") {
                if (comps.size() != 1 || comps[0].constant)
                    where.fail(path, "is not one id per particle");
                l.id = comps[0];
                continue;
            }
            AttributeInfo a{name, static_cast<int>(comps.size()), comps[0].type, {}};
            for (const Component& c : comps) a.sources.push_back(c.path.substr(base.size()));
            info.attributeNames.push_back(name);
            addAttribute(mAttributes, a);
            l.attributes.emplace_back(std::move(a), std::move(comps));
        } catch (const IngestError& e) {
            mLog.add("skip:" + name, std::string(e.what()) + "; skipped");
        }
    }
}

void Scanner::finish(const h5::Where& where, const std::vector<StepInfo>& steps) const {
    if (mSpecies.empty()) {
        // Say why: iterations that could not be scanned never listed their species.
        const auto bad = std::count_if(steps.begin(), steps.end(),
                                       [](const StepInfo& s) { return s.problem.has_value(); });
        const auto firstBad = std::find_if(steps.begin(), steps.end(),
                                           [](const StepInfo& s) { return s.problem.has_value(); });
        if (bad == 0) where.fail("", "no particle species in any iteration");
        where.fail("", "no particle species found: " + std::to_string(bad) + " of " +
                           std::to_string(steps.size()) + " iterations cannot be read (" +
                           firstBad->location + ": " + *firstBad->problem + ")");
    }
    if (std::find(mAllSpecies.begin(), mAllSpecies.end(), mSpecies) != mAllSpecies.end()) return;
    std::string have;
    for (const std::string& s : mAllSpecies) have += (have.empty() ? "" : ", ") + s;
    where.fail(
        "", "no species '" + mSpecies + "' (the file has: " + (have.empty() ? "none" : have) + ")");
}

std::vector<std::pair<std::string, std::string>> Scanner::properties(
    const std::vector<std::string>& files) const {
    std::vector<std::pair<std::string, std::string>> p = mRoot.about;
    p.emplace_back("openPMD", mRoot.version + ", " + mRoot.encoding);
    p.emplace_back("species", mSpeciesCounts);
    p.emplace_back("species read",
                   mSpecies + (mAllSpecies.size() > 1 ? " (--species NAME for another)" : ""));
    if (mFirst) {
        std::string unit, offset;
        for (int a = 0; a < 3; ++a) {
            if (const auto& c = mFirst->position[a])
                unit += std::string(unit.empty() ? "" : ", ") + kAxes[a] + " " + num(c->unitSI);
            if (const auto& c = mFirst->offset[a])
                offset += std::string(offset.empty() ? "" : ", ") + kAxes[a] + " " +
                          (c->constant ? "constant " + num(c->value) : scalarTypeName(c->type)) +
                          " (unitSI " + num(c->unitSI) + ")";
        }
        p.emplace_back("position unitSI", unit);
        p.emplace_back("positionOffset", offset.empty() ? "none (0)" : offset);
    }
    p.emplace_back("units",
                   "positions in m (position·unitSI + positionOffset·unitSI), time in s "
                   "(time·timeUnitSI), attributes in SI (·unitSI)");
    p.emplace_back("timeUnitSI", mTimeUnitSI ? num(*mTimeUnitSI) : "none (1 assumed)");
    if (!files.empty())
        p.emplace_back("files", std::to_string(files.size()) + " (" +
                                    series::fileName(files.front()) + " .. " +
                                    series::fileName(files.back()) + ")");
    return p;
}

void readComponent(hid_t dataset, const Component& c, std::size_t first, std::size_t n, double* dst,
                   bool add, std::vector<char>& scratch, const h5::Where& where) {
    const double u = c.unitSI;
    if (c.constant) {
        const double v = c.value * u;
        for (std::size_t i = 0; i < n; ++i) dst[i] = (add ? dst[i] : 0.0) + v;
        return;
    }
    // Read as stored and convert here: HDF5's own float32/int32 -> double conversion costs
    // several times this loop (PIConGPU writes float32 positions with int32 offsets).
    scratch.resize(n * h5::sizeOf(c.type));
    h5::readStored(dataset, c.type, {first}, {n}, scratch.data(), c.path, where);
    auto convert = [&](const auto* src) {
        if (add)
            for (std::size_t i = 0; i < n; ++i) dst[i] += static_cast<double>(src[i]) * u;
        else
            for (std::size_t i = 0; i < n; ++i) dst[i] = static_cast<double>(src[i]) * u;
    };
    const void* raw = scratch.data();
    switch (c.type) {
        case ScalarType::Int8:
            convert(static_cast<const std::int8_t*>(raw));
            break;
        case ScalarType::UInt8:
            convert(static_cast<const std::uint8_t*>(raw));
            break;
        case ScalarType::Int16:
            convert(static_cast<const std::int16_t*>(raw));
            break;
        case ScalarType::UInt16:
            convert(static_cast<const std::uint16_t*>(raw));
            break;
        case ScalarType::Int32:
            convert(static_cast<const std::int32_t*>(raw));
            break;
        case ScalarType::UInt32:
            convert(static_cast<const std::uint32_t*>(raw));
            break;
        case ScalarType::Int64:
            convert(static_cast<const std::int64_t*>(raw));
            break;
        case ScalarType::UInt64:
            convert(static_cast<const std::uint64_t*>(raw));
            break;
        case ScalarType::Float32:
            convert(static_cast<const float*>(raw));
            break;
        case ScalarType::Float64:
            convert(static_cast<const double*>(raw));
            break;
    }
}

bool readPositionWithOffset(hid_t posDs, const Component& pos, hid_t offDs, const Component& off,
                            std::size_t first, std::size_t n, double* dst,
                            std::vector<char>& scratchPos, std::vector<char>& scratchOff,
                            const h5::Where& where) {
    const bool posOk = pos.type == ScalarType::Float32 || pos.type == ScalarType::Float64;
    const bool offOk = off.type == ScalarType::Int32 || off.type == ScalarType::Int64 ||
                       off.type == ScalarType::Float32 || off.type == ScalarType::Float64;
    if (pos.constant || off.constant || !posOk || !offOk) return false;
    scratchPos.resize(n * h5::sizeOf(pos.type));
    scratchOff.resize(n * h5::sizeOf(off.type));
    h5::readStored(posDs, pos.type, {first}, {n}, scratchPos.data(), pos.path, where);
    h5::readStored(offDs, off.type, {first}, {n}, scratchOff.data(), off.path, where);
    const double u = pos.unitSI, v = off.unitSI;
    auto fuse = [&](const auto* p, const auto* o) {
        for (std::size_t i = 0; i < n; ++i) {
            const double a = static_cast<double>(p[i]) * u;  // as readComponent: rounded...
            const double b = static_cast<double>(o[i]) * v;
            dst[i] = a + b;  // ...then added
        }
    };
    auto withOffset = [&](const auto* p) {
        const void* o = scratchOff.data();
        switch (off.type) {
            case ScalarType::Int32:
                if constexpr (std::is_same_v<std::remove_cv_t<std::remove_pointer_t<decltype(p)>>,
                                             float>)
                    rows::scaleAdd(p, static_cast<const std::int32_t*>(o), u, v, n, dst);
                else
                    fuse(p, static_cast<const std::int32_t*>(o));
                break;
            case ScalarType::Int64:
                fuse(p, static_cast<const std::int64_t*>(o));
                break;
            case ScalarType::Float32:
                fuse(p, static_cast<const float*>(o));
                break;
            default:
                fuse(p, static_cast<const double*>(o));
                break;
        }
    };
    if (pos.type == ScalarType::Float32)
        withOffset(reinterpret_cast<const float*>(scratchPos.data()));
    else
        withOffset(reinterpret_cast<const double*>(scratchPos.data()));
    return true;
}

void readAttribute(hid_t file, const std::vector<Component>& components, std::size_t count,
                   std::vector<float>& values, const h5::Where& where) {
    const std::size_t nc = components.size();
    std::vector<float> part;
    for (std::size_t k = 0; k < nc; ++k) {
        const Component& c = components[k];
        if (c.constant) {
            const auto v = static_cast<float>(c.value * c.unitSI);
            for (std::size_t r = 0; r < count; ++r) values[r * nc + k] = v;
            continue;
        }
        float* src = values.data();
        if (nc > 1) part.resize(count), src = part.data();
        const h5::Handle ds = h5::openDataset(file, c.path, where);
        h5::readFloats(ds.get(), {0}, {count}, src, c.path, where);
        if (nc > 1 || c.unitSI != 1.0)
            for (std::size_t r = 0; r < count; ++r)
                values[r * nc + k] = static_cast<float>(static_cast<double>(src[r]) * c.unitSI);
    }
}

}  // namespace plume::ingest::openpmd
