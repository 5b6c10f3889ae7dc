// SPDX-License-Identifier: MIT
#include "plume/ingest/Dataset.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>

#include "Readers.h"
#include "Util.h"

namespace plume::ingest {

const std::vector<LayoutEntry>& detectableLayouts() {
    // Each probe looks for its layout's own marker (Step# groups, the openPMD root attribute,
    // /h5md or /particles/*/position, /Header with PartType groups), so the order only
    // matters for files that carry two markers.
    static const std::vector<LayoutEntry> layouts = {
        {"H5Part", "H5Part (/Step#<n> groups)", false, probeH5Part,
         [](h5::Handle file, const std::string& path, const series::Input&,
            const OpenOptions& options) { return openH5Part(std::move(file), path, options); }},
        {"openPMD", "openPMD (root attribute openPMD)", true, probeOpenPmd, openOpenPmd},
        {"H5MD", "H5MD (/h5md, /particles/<group>/position)", false, probeH5md,
         [](h5::Handle file, const std::string& path, const series::Input&,
            const OpenOptions& options) { return openH5md(std::move(file), path, options); }},
        {"PartType", "GADGET/SWIFT snapshots (/Header, /PartType<k>)", true, probePartType,
         openPartType},
    };
    return layouts;
}

namespace {

// A selection flag given for a file of another layout is a mistake worth naming.
void checkSelections(const std::string& layout, const OpenOptions& options,
                     const std::string& path) {
    struct Selection {
        bool given;
        const char* flag;
        const char* owner;
    };
    const Selection selections[] = {{!options.species.empty(), "--species", "openPMD"},
                                    {!options.group.empty(), "--group", "H5MD"},
                                    {options.partType.has_value(), "--part-type", "PartType"}};
    for (const Selection& s : selections)
        if (s.given && layout != s.owner)
            throw IngestError(path, "", std::nullopt,
                              std::string(s.flag) + " selects within " + s.owner +
                                  " files, but this is " + layout);
}

std::string lookedFor() {
    std::string looked;
    for (const LayoutEntry& layout : detectableLayouts())
        looked += (looked.empty() ? "" : ", ") + std::string(layout.lookedFor);
    return looked;
}

}  // namespace

struct Dataset::Impl {
    std::filesystem::path path;
    std::unique_ptr<Reader> reader;
    OpenOptions options;
    mutable std::mutex boundsMutex;
    mutable std::optional<Extent> firstExtent;
};

Dataset::Dataset(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
Dataset::Dataset(Dataset&&) noexcept = default;
Dataset& Dataset::operator=(Dataset&&) noexcept = default;
Dataset::~Dataset() = default;

Dataset Dataset::open(const std::filesystem::path& path, const OpenOptions& options) {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->options = options;
    const std::string given = path.string();
    const series::Input input = series::classify(given);
    if (options.plain) {
        if (input.kind != series::Input::Kind::File)
            throw IngestError(given, "", std::nullopt,
                              "the plain layout reads one file: name a file, not a folder or a "
                              "pattern");
        checkSelections("plain", options, given);
        impl->reader = openPlain(h5::openFile(given), given, *options.plain);
        return Dataset(std::move(impl));
    }
    if (input.kind == series::Input::Kind::File) {
        h5::Handle file = h5::openFile(given);
        for (const LayoutEntry& layout : detectableLayouts()) {
            if (!layout.probe(file.get())) continue;
            checkSelections(layout.name, options, given);
            impl->reader = layout.open(std::move(file), given, input, options);
            return Dataset(std::move(impl));
        }
        std::string top;
        try {
            const std::vector<std::string> names = h5::linkNames(file.get(), "/", {given, {}});
            for (std::size_t i = 0; i < names.size() && i < 8; ++i)
                top += (top.empty() ? "" : ", ") + names[i];
            if (names.size() > 8) top += ", ...";
        } catch (const IngestError&) {
        }
        throw IngestError(given, "", std::nullopt,
                          "no particle layout recognised (looked for " + lookedFor() +
                              "; the top level holds: " + (top.empty() ? "nothing" : top) +
                              "); for any other file name the positions with --positions PATH");
    }
    // A folder or a pattern: the first candidate that opens and probes decides the layout;
    // the reader then gathers the members (damaged ones become steps that cannot be read).
    std::size_t hdf5 = 0;
    for (const std::string& candidate : input.candidates) {
        h5::Handle file;
        try {
            file = h5::openFile(candidate);
        } catch (const IngestError&) {
            continue;
        }
        ++hdf5;
        for (const LayoutEntry& layout : detectableLayouts()) {
            if (!layout.probe(file.get())) continue;
            if (!layout.series)
                throw IngestError(given, "", std::nullopt,
                                  candidate + " is " + layout.name +
                                      ", which keeps all steps in one file: open that file "
                                      "instead of a folder or a pattern");
            checkSelections(layout.name, options, given);
            impl->reader = layout.open(std::move(file), candidate, input, options);
            return Dataset(std::move(impl));
        }
    }
    const bool folder = input.kind == series::Input::Kind::Folder;
    throw IngestError(given, "", std::nullopt,
                      std::string(folder ? "is a folder with " : "matches ") +
                          std::to_string(input.candidates.size()) + " files (" +
                          std::to_string(hdf5) +
                          " of them HDF5) but no series of particle files; a folder or a pattern "
                          "opens fileBased openPMD iterations or PartType snapshots (looked for " +
                          lookedFor() + ")");
}

const std::filesystem::path& Dataset::path() const noexcept { return mImpl->path; }
std::string Dataset::layout() const { return mImpl->reader->layout(); }
std::size_t Dataset::stepCount() const { return mImpl->reader->stepCount(); }

const StepInfo& Dataset::step(std::size_t i) const {
    if (i >= stepCount())
        throw IngestError(mImpl->path.string(), "", i,
                          "no such step (the file has " + std::to_string(stepCount()) + ")");
    return mImpl->reader->step(i);
}

std::vector<AttributeInfo> Dataset::attributes() const { return mImpl->reader->attributes(); }
Identity Dataset::identity() const {
    return mImpl->reader->hasIds() ? Identity::Ids : Identity::Index;
}
std::optional<double> Dataset::seedVolume() const { return mImpl->reader->seedVolume(); }
std::vector<std::pair<std::string, std::string>> Dataset::properties() const {
    return mImpl->reader->properties();
}

std::vector<std::string> Dataset::warnings() const {
    std::vector<std::string> out = mImpl->reader->warnings();
    if (identity() == Identity::Index && stepCount() > 1) {
        const std::size_t n0 = mImpl->reader->step(0).count;
        for (std::size_t i = 1; i < stepCount(); ++i) {
            const StepInfo& s = mImpl->reader->step(i);
            if (!s.problem && s.count != n0) {
                out.push_back("no particle ids: particles are matched across steps by row, but "
                              "the count changes (step 0 has " + std::to_string(n0) + ", step " +
                              std::to_string(i) + " has " + std::to_string(s.count) +
                              "); trajectories across those steps are unreliable");
                break;
            }
        }
    }
    return out;
}

SourceIdentity Dataset::source() const {
    SourceIdentity id;
    std::error_code ec;
    std::filesystem::path abs = std::filesystem::weakly_canonical(mImpl->path, ec);
    id.path = (ec ? std::filesystem::absolute(mImpl->path) : abs).string();
    id.size = std::filesystem::file_size(mImpl->path, ec);
    if (ec) id.size = 0;  // a folder or a pattern: the signature lists each member's size
    const auto mtime = std::filesystem::last_write_time(mImpl->path, ec);
    if (!ec)
        id.mtimeNs = std::chrono::duration_cast<std::chrono::nanoseconds>(mtime.time_since_epoch())
                         .count();
    id.layout = layout() + ":" + mImpl->reader->layoutSignature();
    return id;
}

std::vector<std::string> Dataset::files() const { return mImpl->reader->files(); }

std::string SourceIdentity::key() const {
    return path + "|" + std::to_string(size) + "|" + std::to_string(mtimeNs) + "|" + layout;
}

ParticleStep Dataset::readStep(std::size_t i, const ReadRequest& request) const {
    ParticleStep step;
    readStep(i, request, step);
    return step;
}

void Dataset::readStep(std::size_t i, const ReadRequest& request, ParticleStep& into) const {
    const StepInfo& info = step(i);
    // Refuse before reading: what this step decodes to, plus the transient chunk buffers.
    std::size_t perParticle = 3 * sizeof(float) + sizeof(std::int64_t);
    const std::vector<AttributeInfo> all = attributes();
    for (const AttributeInfo& a : all) {
        const bool wanted = request.allAttributes ||
                            std::find(request.attributes.begin(), request.attributes.end(),
                                      a.name) != request.attributes.end();
        if (wanted) perParticle += sizeof(float) * static_cast<std::size_t>(a.components);
    }
    double bytes = static_cast<double>(info.count) * static_cast<double>(perParticle) +
                   3.0 * sizeof(double) * static_cast<double>(std::min(info.count, kChunkRows));
    if (bytes > static_cast<double>(mImpl->options.maxReadBytes))
        throw IngestError(mImpl->path.string(), info.location, i,
                          "declares " + std::to_string(info.count) + " particles, which need " +
                              formatBytes(bytes) + " in memory, above the read cap of " +
                              formatBytes(static_cast<double>(mImpl->options.maxReadBytes)) +
                              " (raise it with --max-read SIZE or PLUME_MAX_READ)");
    StepAssembler out(i, info.time, info.count, mImpl->path.string() + ": " + info.location,
                      std::move(into));
    into = ParticleStep{};
    mImpl->reader->readStep(i, request, out);
    into = out.finish();
}

Bounds Dataset::firstStepBounds() const { return firstStepExtent().full; }

Extent Dataset::firstStepExtent() const {
    std::lock_guard lock(mImpl->boundsMutex);
    if (!mImpl->firstExtent) {
        if (stepCount() == 0) return Extent{};
        mImpl->firstExtent = robustExtent(readStep(0));  // with ids: they name the outliers
    }
    return *mImpl->firstExtent;
}

Bounds Dataset::allStepsBounds(std::vector<std::string>* failed) const {
    Bounds all;
    ReadRequest positionsOnly;
    positionsOnly.ids = false;
    for (std::size_t i = 0; i < stepCount(); ++i) {
        try {
            all.extend(readStep(i, positionsOnly).bounds);
        } catch (const IngestError& e) {
            if (failed) failed->push_back(e.what());
        }
    }
    return all;
}

}  // namespace plume::ingest
