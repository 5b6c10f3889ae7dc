// SPDX-License-Identifier: MIT
#include "plume/ingest/Dataset.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include "Readers.h"
#include "Util.h"
#include "plume/Bytes.h"
#include "plume/Hash.h"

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

// A file carrying the markers of several layouts is read as the first in probing order; the
// others are named, since the choice decides which data is shown.
std::optional<std::string> severalLayouts(hid_t file, const LayoutEntry& chosen) {
    std::string others;
    for (const LayoutEntry& layout : detectableLayouts())
        if (&layout != &chosen && layout.probe(file))
            others += (others.empty() ? "" : ", ") + std::string(layout.lookedFor);
    if (others.empty()) return std::nullopt;
    std::string order;
    for (const LayoutEntry& layout : detectableLayouts())
        order += (order.empty() ? "" : ", ") + std::string(layout.name);
    return std::string("the file carries the markers of several layouts: read as ") +
           chosen.lookedFor + ", the first in probing order (" + order + "); also found: " + others;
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
    mutable std::mutex
        readMutex;  // one read at a time: the reader's handles and buffers (Dataset.h)
    mutable std::once_flag sourceOnce;
    mutable SourceIdentity sourceId;
    std::vector<std::string> openWarnings;  // found by Dataset::open itself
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
            if (auto w = severalLayouts(file.get(), layout))
                impl->openWarnings.push_back(given + ": " + *w);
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
            if (auto w = severalLayouts(file.get(), layout))
                impl->openWarnings.push_back(candidate + ": " + *w);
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

const std::filesystem::path& Dataset::path() const noexcept {
    return mImpl->path;
}
std::string Dataset::layout() const {
    return mImpl->reader->layout();
}
std::size_t Dataset::stepCount() const {
    return mImpl->reader->stepCount();
}

const StepInfo& Dataset::step(std::size_t i) const {
    if (i >= stepCount())
        throw IngestError(mImpl->path.string(), "", i,
                          "no such step (the file has " + std::to_string(stepCount()) + ")");
    return mImpl->reader->step(i);
}

std::vector<AttributeInfo> Dataset::attributes() const {
    return mImpl->reader->attributes();
}
Identity Dataset::identity() const {
    return mImpl->reader->hasIds() ? Identity::Ids : Identity::Index;
}
std::optional<double> Dataset::seedVolume() const {
    return mImpl->reader->seedVolume();
}
std::vector<std::pair<std::string, std::string>> Dataset::properties() const {
    return mImpl->reader->properties();
}

std::vector<std::string> Dataset::warnings() const {
    std::vector<std::string> out = mImpl->openWarnings;
    const std::vector<std::string> scanned = mImpl->reader->warnings();
    out.insert(out.end(), scanned.begin(), scanned.end());
    // A NaN time sorts nowhere and labels nothing: said once, with the count.
    std::size_t nanTimes = 0, firstNan = 0;
    for (std::size_t i = 0; i < stepCount(); ++i)
        if (!std::isfinite(mImpl->reader->step(i).time) && nanTimes++ == 0) firstNan = i;
    if (nanTimes > 0)
        out.push_back(std::to_string(nanTimes) + " of " + std::to_string(stepCount()) +
                      " steps have a NaN or infinite time (first: step " +
                      std::to_string(firstNan) + ", " + mImpl->reader->step(firstNan).location +
                      "): steps keep the file's order, their times are not usable");
    if (identity() == Identity::Index && stepCount() > 1) {
        const std::size_t n0 = mImpl->reader->step(0).count;
        for (std::size_t i = 1; i < stepCount(); ++i) {
            const StepInfo& s = mImpl->reader->step(i);
            if (!s.problem && s.count != n0) {
                out.push_back(
                    "no particle ids: particles are matched across steps by row, but "
                    "the count changes (step 0 has " +
                    std::to_string(n0) + ", step " + std::to_string(i) + " has " +
                    std::to_string(s.count) + "); trajectories across those steps are unreliable");
                break;
            }
        }
    }
    return out;
}

SourceMember stampFile(const std::string& path, bool light) {
    SourceMember m;
    m.path = path;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return m;
    m.size = std::uintmax_t(st.st_size);
    m.mtimeNs = std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    if (!S_ISREG(st.st_mode)) return m;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return m;
    // The head holds the HDF5 superblock and, for most writers, the root group's metadata; the
    // tail holds metadata written last (h5py, HDF5 1.10 paged files); the blocks between land
    // in data chunks. Small files are hashed whole.
    const std::size_t edge = light ? (16u << 10) : (64u << 10), block = 4u << 10;
    const std::size_t blocks = light ? 4 : 32;
    const std::uint64_t size = m.size;
    std::vector<std::pair<std::uint64_t, std::size_t>> ranges;
    if (size <= 2 * edge + blocks * block) {
        ranges.emplace_back(0, std::size_t(size));
    } else {
        ranges.emplace_back(0, edge);
        const std::uint64_t span = size - 2 * edge - block;
        for (std::size_t b = 0; b < blocks; ++b)
            ranges.emplace_back(edge + span * (2 * b + 1) / (2 * blocks), block);
        ranges.emplace_back(size - edge, edge);
    }
    std::vector<char> buf;
    std::uint64_t h = kFnvOffset;
    for (const auto& [offset, n] : ranges) {
        buf.resize(n);
        std::size_t got = 0;
        while (got < n) {
            const ssize_t r = ::pread(fd, buf.data() + got, n - got, off_t(offset + got));
            if (r < 0 && errno == EINTR) continue;
            if (r <= 0) break;
            got += std::size_t(r);
        }
        h = fnv1a(&offset, sizeof offset, h);
        h = fnv1a(buf.data(), got, h);
    }
    ::close(fd);
    m.sample = h;
    return m;
}

SourceIdentity Dataset::source() const {
    // Computed once: the readers scanned the files when the dataset was opened, so a file
    // changed after that is a new Dataset's business.
    std::call_once(mImpl->sourceOnce, [this] {
        SourceIdentity& id = mImpl->sourceId;
        std::error_code ec;
        std::filesystem::path abs = std::filesystem::weakly_canonical(mImpl->path, ec);
        id.path = (ec ? std::filesystem::absolute(mImpl->path) : abs).string();
        id.base = std::filesystem::is_directory(id.path, ec)
                      ? id.path
                      : std::filesystem::path(id.path).parent_path().string();
        id.size = std::filesystem::file_size(mImpl->path, ec);
        if (ec) id.size = 0;  // a folder or a pattern: the members say what changed
        const auto mtime = std::filesystem::last_write_time(mImpl->path, ec);
        if (!ec)
            id.mtimeNs =
                std::chrono::duration_cast<std::chrono::nanoseconds>(mtime.time_since_epoch())
                    .count();
        id.layout = layout() + ":" + mImpl->reader->layoutSignature();
        const std::vector<std::string> members = mImpl->reader->files();
        const bool light = members.size() > 64;  // long series: ~32 KiB read per member
        // Canonical like `path`: the key must not depend on how the file was named (relative to
        // the working folder, or through a symlinked parent), or the same files bake twice.
        for (const std::string& f : members) {
            const std::filesystem::path canon = std::filesystem::weakly_canonical(f, ec);
            id.members.push_back(
                stampFile(ec ? std::filesystem::absolute(f).string() : canon.string(), light));
        }
    });
    return mImpl->sourceId;
}

std::vector<std::string> Dataset::files() const {
    return mImpl->reader->files();
}

std::string nameBelow(const std::string& file, const std::string& base) {
    const std::filesystem::path f(file);
    if (!base.empty()) {
        const std::filesystem::path rel = f.lexically_relative(base);
        if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
    }
    return f.filename().string();
}

std::string SourceIdentity::key() const {
    std::uint64_t h = kFnvOffset;
    for (const SourceMember& m : members) {
        const std::string name = nameBelow(m.path, base);
        h = fnv1a(name.data(), name.size(), h);
        const std::uint64_t v[3] = {std::uint64_t(m.size), std::uint64_t(m.mtimeNs), m.sample};
        h = fnv1a(v, sizeof v, h);
    }
    // "v2": keys before it began with the absolute path (caches keyed so are not served).
    return "v2|" + std::filesystem::path(path).filename().string() + "|" + std::to_string(size) +
           "|" + std::to_string(mtimeNs) + "|" + layout + "|" + std::to_string(members.size()) +
           ":" + hex16(h);
}

ParticleStep Dataset::readStep(std::size_t i, const ReadRequest& request) const {
    ParticleStep step;
    readStep(i, request, step);
    return step;
}

namespace {

/// Keeps every stride-th particle of a whole read (ReadRequest::stride for the layouts that
/// cannot select it themselves): offsets, ids and attributes of the same rows, bounds anew.
void keepEveryNth(ParticleStep& s, std::size_t stride) {
    const std::size_t n = (s.count() + stride - 1) / stride;
    Bounds bounds;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t from = k * stride;
        for (int c = 0; c < 3; ++c) s.offsets[3 * k + c] = s.offsets[3 * from + c];
        if (!s.ids.empty()) s.ids[k] = s.ids[from];
        bounds.extend(s.position(k));
    }
    s.offsets.resize(3 * n);
    if (!s.ids.empty()) s.ids.resize(n);
    for (AttributeData& a : s.attributes) {
        const std::size_t c = static_cast<std::size_t>(a.components);
        for (std::size_t k = 0; k < n; ++k)
            std::copy_n(a.values.begin() + std::ptrdiff_t(k * stride * c), c,
                        a.values.begin() + std::ptrdiff_t(k * c));
        a.values.resize(n * c);
    }
    s.bounds = bounds;
}

}  // namespace

void Dataset::readStep(std::size_t i, const ReadRequest& request, ParticleStep& into) const {
    if (request.stride == 0)
        throw IngestError(mImpl->path.string(), step(i).location, i,
                          "internal: a read stride of 0");
    if (request.stride > 1 && !mImpl->reader->readsStrided(request)) {
        ReadRequest whole = request;
        whole.stride = 1;
        readStep(i, whole, into);
        keepEveryNth(into, request.stride);
        return;
    }
    const StepInfo& info = step(i);
    const std::size_t rows = (info.count + request.stride - 1) / request.stride;
    // Refuse before reading: what this step decodes to, plus the transient chunk buffers.
    std::size_t perParticle = 3 * sizeof(float) + sizeof(std::int64_t);
    const std::vector<AttributeInfo> all = attributes();
    for (const AttributeInfo& a : all) {
        const bool wanted =
            request.allAttributes || std::find(request.attributes.begin(), request.attributes.end(),
                                               a.name) != request.attributes.end();
        if (wanted) perParticle += sizeof(float) * static_cast<std::size_t>(a.components);
    }
    double bytes = static_cast<double>(rows) * static_cast<double>(perParticle) +
                   3.0 * sizeof(double) * static_cast<double>(std::min(rows, kChunkRows));
    if (bytes > static_cast<double>(mImpl->options.maxReadBytes))
        throw IngestError(mImpl->path.string(), info.location, i,
                          "declares " + std::to_string(info.count) + " particles, which need " +
                              formatBytes(bytes) + " in memory, above the read cap of " +
                              formatBytes(static_cast<double>(mImpl->options.maxReadBytes)) +
                              " (raise it with --max-read SIZE or PLUME_MAX_READ)");
    StepAssembler out(i, info.time, rows, mImpl->path.string() + ": " + info.location,
                      std::move(into));
    into = ParticleStep{};
    std::lock_guard lock(mImpl->readMutex);
    mImpl->reader->readStep(i, request, out);
    into = out.finish();
    if (request.stride > 1 && !into.idsFromFile)  // the assembler counted the rows it was given
        for (std::int64_t& id : into.ids) id *= std::int64_t(request.stride);
}

StreamedStep Dataset::streamStep(std::size_t i, const StepChunkSink& sink) const {
    const StepInfo& info = step(i);
    StepAssembler out(i, info.time, info.count, mImpl->path.string() + ": " + info.location, sink);
    ReadRequest positionsOnly;
    positionsOnly.ids = false;
    {
        std::lock_guard lock(mImpl->readMutex);
        mImpl->reader->readStep(i, positionsOnly, out);
    }
    const std::size_t kept = out.keptRows();
    ParticleStep s = out.finish();
    return {s.index, s.time, s.origin, kept, s.droppedNonFinite, s.bounds, std::move(s.warnings)};
}

Bounds Dataset::firstStepBounds() const {
    return firstStepExtent().full;
}

Extent Dataset::firstStepExtent() const {
    std::lock_guard lock(mImpl->boundsMutex);
    if (!mImpl->firstExtent) {
        if (stepCount() == 0) return Extent{};
        mImpl->firstExtent = stepExtent(0);
    }
    return *mImpl->firstExtent;
}

bool Dataset::knowsFirstStepExtent() const {
    std::lock_guard lock(mImpl->boundsMutex);
    return mImpl->firstExtent.has_value();
}

void Dataset::provideFirstStepExtent(Extent extent) const {
    std::lock_guard lock(mImpl->boundsMutex);
    mImpl->firstExtent = std::move(extent);
}

Extent Dataset::stepExtent(std::size_t i) const {
    // Held when small enough, with ids (they name the outliers); streamed above the row
    // threshold, or where the whole read would break the read cap.
    const double held = double(step(i).count) * (3 * sizeof(float) + sizeof(std::int64_t));
    if (step(i).count <= mImpl->options.streamExtentAboveRows &&
        held <= double(mImpl->options.maxReadBytes))
        return robustExtent(readStep(i));
    // Two passes: the strided sample gives the fence, the second pass the box inside it.
    const std::size_t stride = std::max<std::size_t>(1, step(i).count / Extent::kSample);
    std::array<std::vector<double>, 3> sample;
    std::size_t kept = 0;
    const StreamedStep s = streamStep(i, [&](const glm::dvec3&, std::span<const float> off) {
        for (std::size_t k = 0; k < off.size() / 3; ++k, ++kept)
            if (kept % stride == 0)
                for (std::size_t a = 0; a < 3; ++a) sample[a].push_back(double(off[3 * k + a]));
    });
    Extent e;
    e.full = e.box = s.bounds;
    e.count = s.count;
    ExtentScan scan;
    if (s.count < Extent::kMinForFence || !extentFence(sample, scan.lo, scan.hi)) return e;
    kept = 0;
    streamStep(i, [&](const glm::dvec3&, std::span<const float> off) {
        scan.add(off, kept);
        kept += off.size() / 3;
    });
    e.outlierIds = scan.outliers;
    scan.finish(e, s.origin);
    return e;
}

Bounds Dataset::allStepsBounds(std::vector<std::string>* failed) const {
    Bounds all;
    for (std::size_t i = 0; i < stepCount(); ++i) {
        try {  // streamed: the bounds need no rows held
            all.extend(streamStep(i, [](const glm::dvec3&, std::span<const float>) {}).bounds);
        } catch (const IngestError& e) {
            if (failed) failed->push_back(e.what());
        }
    }
    return all;
}

}  // namespace plume::ingest
