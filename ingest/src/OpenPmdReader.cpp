// SPDX-License-Identifier: MIT
// openPMD 1.0/1.1 and the 2.0 draft: species under <basePath><particlesPath>, one iteration
// per group (groupBased, /data/<n>/), per file (fileBased, iterationFormat such as data%T.h5)
// or the one iteration at /data/ (variableBased, 2.0). Any record component may be a dataset
// or a constant record (a group with `value` and `shape`).
#include <algorithm>
#include <filesystem>

#include "OpenPmdScan.h"
#include "Util.h"

namespace plume::ingest {

namespace {

class OpenPmdReader final : public Reader {
  public:
    OpenPmdReader(h5::Handle file, std::string path, const series::Input& input,
                  const OpenOptions& options)
        : mPath(std::move(path)) {
        const h5::Where where{mPath, std::nullopt};
        mRoot = openpmd::readRoot(file.get(), where);
        const bool fileBased = mRoot.encoding == "fileBased";
        if (!fileBased && input.kind != series::Input::Kind::File)
            where.fail("", "is a " + mRoot.encoding +
                               " openPMD file, all iterations in one "
                               "file: open it instead of a folder or a pattern");
        mScanner.emplace(mRoot, options.species, mWarnings);
        if (fileBased) {
            const auto pattern = series::iterationFormatName(mRoot.iterationFormat);
            if (!pattern)
                where.fail("/", "iterationFormat '" + mRoot.iterationFormat + "' has no %T");
            file.reset();  // members are opened one at a time, at scan and per read
            for (const series::Member& m : series::members(input, mPath, pattern)) {
                const std::string name = series::fileName(m.path);
                scan(m.path, name + ":", m.number, nullptr);
                mFiles.push_back(m.path);
                mFingerprint.add(name + ":" + std::to_string(fileSize(m.path)));
            }
            if (mFiles.size() == 1 && !pattern->match(series::fileName(mPath)))
                mWarnings.add("pattern", series::fileName(mPath) + " does not match " +
                                             mRoot.iterationFormat + ": read on its own");
        } else {
            mFile = std::move(file);
            for (const openpmd::IterationRef& ref :
                 openpmd::groupIterations(mFile.get(), mRoot, where, mWarnings))
                scan(mPath, "", ref.number, &ref);
        }
        mScanner->finish(where, mSteps);
        mProperties = mScanner->properties(mFiles);
        mFingerprint.add(mRoot.encoding + "|" + mScanner->species());
        for (const StepInfo& s : mSteps)
            mFingerprint.add(s.location + ":" + std::to_string(s.count));
    }

    std::string layout() const override { return "openPMD"; }
    std::size_t stepCount() const override { return mSteps.size(); }
    const StepInfo& step(std::size_t i) const override { return mSteps.at(i); }
    std::vector<AttributeInfo> attributes() const override { return mScanner->attributes(); }
    bool hasIds() const override {
        for (std::size_t i = 0; i < mSteps.size(); ++i)
            if (!mLayouts[i].id && !mLayouts[i].problem && mSteps[i].count > 0) return false;
        return !mSteps.empty();
    }
    std::vector<std::string> warnings() const override { return mWarnings.lines(); }
    std::string layoutSignature() const override { return mFingerprint.hex(); }
    std::vector<std::string> files() const override {
        return mFiles.empty() ? std::vector<std::string>{mPath} : mFiles;
    }
    std::vector<std::pair<std::string, std::string>> properties() const override {
        return mProperties;
    }

    void readStep(std::size_t i, const ReadRequest& request, StepAssembler& out) const override {
        const StepInfo& info = mSteps.at(i);
        const openpmd::Layout& l = mLayouts[i];
        const h5::Where where{l.file, i};
        if (info.problem) where.fail(info.location, *info.problem);
        h5::Handle own;
        if (!mFile && info.count > 0) own = h5::openFile(l.file);
        const hid_t file = mFile ? mFile.get() : own.get();
        // Every position and offset dataset opened once for the step, not once per chunk.
        h5::Handle pos[3], off[3];
        for (int a = 0; a < 3; ++a) {
            if (l.position[a] && !l.position[a]->constant)
                pos[a] = h5::openDataset(file, l.position[a]->path, where);
            if (l.offset[a] && !l.offset[a]->constant)
                off[a] = h5::openDataset(file, l.offset[a]->path, where);
        }
        if (l.float32) {
            streamPositions<float>(
                info.count, out,
                [&](std::size_t first, std::size_t n, float* x, float* y, float* z) {
                    float* dst[3] = {x, y, z};
                    for (int a = 0; a < 3; ++a) {
                        if (!l.position[a]) {
                            std::fill(dst[a], dst[a] + n, 0.0f);
                            continue;
                        }
                        h5::readFloats(pos[a].get(), {first}, {n}, dst[a], l.position[a]->path,
                                       where);
                    }
                });
        } else {
            thread_local std::vector<char> tmp, tmp2;  // fresh pages cost more than reads
            streamPositions<double>(
                info.count, out,
                [&](std::size_t first, std::size_t n, double* x, double* y, double* z) {
                    double* dst[3] = {x, y, z};
                    for (int a = 0; a < 3; ++a) {
                        if (l.position[a] && l.offset[a] &&
                            openpmd::readPositionWithOffset(pos[a].get(), *l.position[a],
                                                            off[a].get(), *l.offset[a], first, n,
                                                            dst[a], tmp, tmp2, where))
                            continue;  // PIConGPU's float32 + int32: one pass
                        bool written = false;
                        const std::pair<const std::optional<openpmd::Component>*, hid_t> parts[] = {
                            {&l.position[a], pos[a].get()}, {&l.offset[a], off[a].get()}};
                        for (const auto& [c, ds] : parts) {
                            if (!*c) continue;
                            openpmd::readComponent(ds, **c, first, n, dst[a], written, tmp, where);
                            written = true;
                        }
                        if (!written) std::fill(dst[a], dst[a] + n, 0.0);
                    }
                });
        }
        if (request.ids && l.id) {
            std::vector<std::int64_t> ids = out.idBuffer();
            const h5::Handle ds = h5::openDataset(file, l.id->path, where);
            StepAssembler::IdOrder order;
            const std::size_t nonFinite = readIdChunks(
                info.count, ids.data(), order, [&](std::size_t f, std::size_t n, std::int64_t* p) {
                    return h5::readIds(ds.get(), {f}, {n}, p, l.id->path, where);
                });
            out.ids(std::move(ids), nonFinite, &order);
        }
        std::vector<AttributeInfo> available;
        for (const auto& [a, comps] : l.attributes) available.push_back(a);
        for (const AttributeInfo* a :
             requestedAttributes(available, request, where, info.location)) {
            const auto& comps = l.attributes[static_cast<std::size_t>(a - available.data())].second;
            std::vector<float> values = out.attributeBuffer(a->name, a->components);
            openpmd::readAttribute(file, comps, info.count, values, where);
            out.attribute(a->name, a->components, std::move(values));
        }
    }

  private:
    // One step: `ref` is the iteration group of a groupBased or variableBased file; for a
    // fileBased member (`ref` null) the member file is opened and its iteration found.
    void scan(const std::string& file, const std::string& label,
              std::optional<std::uint64_t> number, const openpmd::IterationRef* ref) {
        const std::size_t index = mSteps.size();
        StepInfo info;
        openpmd::Layout l;
        l.file = file;
        info.location =
            label + (ref ? ref->group : "/data/" + (number ? std::to_string(*number) : "?"));
        info.time = static_cast<double>(index);
        try {
            h5::Handle own;
            hid_t loc = mFile.get();
            openpmd::IterationRef found;
            if (!ref) {
                own = h5::openFile(file);
                loc = own.get();
                found = openpmd::memberIteration(loc, mRoot, number, {file, index}, mWarnings);
                ref = &found;
            }
            info.location = label + ref->group;
            mScanner->scanIteration(loc, *ref, {file, index}, info, l);
            info.location = label + l.species;
        } catch (const IngestError& e) {
            info.problem = problemText(e, info.location);
            l.problem = true;
            mWarnings.add("problem", "step " + std::to_string(index) + " (" + info.location +
                                         ") cannot be read: " + *info.problem);
        }
        mSteps.push_back(std::move(info));
        mLayouts.push_back(std::move(l));
    }

    static std::uintmax_t fileSize(const std::string& path) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(path, ec);
        return ec ? 0 : size;
    }

    h5::Handle mFile;  // groupBased / variableBased; fileBased members are opened per read
    std::string mPath;
    openpmd::Root mRoot;
    std::vector<std::string> mFiles;  // fileBased members, in step order
    std::optional<openpmd::Scanner> mScanner;
    std::vector<StepInfo> mSteps;
    std::vector<openpmd::Layout> mLayouts;
    std::vector<std::pair<std::string, std::string>> mProperties;
    util::Fingerprint mFingerprint;
    util::WarningLog mWarnings;
};

}  // namespace

bool probeOpenPmd(hid_t file) {
    return h5::stringAttribute(file, "openPMD").has_value();
}

std::unique_ptr<Reader> openOpenPmd(h5::Handle file, const std::string& path,
                                    const series::Input& input, const OpenOptions& options) {
    return std::make_unique<OpenPmdReader>(std::move(file), path, input, options);
}

}  // namespace plume::ingest
