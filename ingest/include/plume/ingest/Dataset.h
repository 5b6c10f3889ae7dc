// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plume/ingest/Extent.h"
#include "plume/ingest/ParticleStep.h"
#include "plume/ingest/Reader.h"
#include "plume/ingest/Types.h"

namespace plume::ingest {

/// The plain layout: datasets named by the user instead of detected.
struct PlainLayout {
    /// A `[T][N][3]` (or `[N][3]`) dataset, or a group whose `[N][3]` datasets are the steps
    /// in natural sort order.
    std::string positions;
    std::string ids;   ///< `[T][N]`, `[N]` (same every step) or a group like positions
    std::string time;  ///< `[T]` dataset of step times
    std::vector<std::pair<std::string, std::string>> attributes;  ///< name → object path
};

struct OpenOptions {
    std::optional<PlainLayout> plain;  ///< use the plain layout (never detected)
    std::string species;               ///< openPMD: the particle species (default: the first)
    std::string group;                 ///< H5MD: the particle group (default: the first)
    std::optional<int> partType;       ///< PartType snapshots: k of PartType<k> (default: the
                                       ///< first non-empty one)
    /// Refuse any step whose decoded size would exceed this many bytes.
    std::size_t maxReadBytes = defaultMaxReadBytes();
    /// Steps with more rows than this get their extent (stepExtent) from two streamed passes
    /// instead of one read of the whole step: memory stays at one chunk (a 1e8 step read whole
    /// is 2 GB). The same extent, but outliers are named by position, not by id.
    std::size_t streamExtentAboveRows = std::size_t(1) << 24;

    /// Half the physical memory, or PLUME_MAX_READ (bytes, or with KiB/MiB/GiB) when set.
    static std::size_t defaultMaxReadBytes();
};

/// One file of a source as the cache key sees it: what changes with the content and reads the
/// same on every machine that mounts the file (no inode, no ctime).
struct SourceMember {
    std::string path;
    std::uintmax_t size = 0;
    std::int64_t mtimeNs = 0;  ///< modification time with nanoseconds
    std::uint64_t sample = 0;  ///< FNV-1a of sampled bytes: the head (HDF5 superblock and root
                               ///< metadata), the tail, and evenly spaced blocks between
};

/// What identifies the source for the cache: a changed file never serves stale bakes. Trusted:
/// an edit that keeps the size, restores the mtime to the nanosecond and changes no sampled
/// byte goes unnoticed (docs/RELIABILITY.md).
struct SourceIdentity {
    std::string path;  ///< absolute, normalised (where this process sees the source)
    std::string base;  ///< the folder the members' names are taken relative to (the file's own
                       ///< folder, or a series' folder)
    std::uintmax_t size = 0;
    std::int64_t mtimeNs = 0;
    std::string layout;                 ///< layout name + signature
    std::vector<SourceMember> members;  ///< every file the steps are read from
    /// One string of all of the above but where the files are: names below `base`, sizes,
    /// times, sampled bytes and the layout. The same files seen through another mount point,
    /// a bind mount or another machine's path give the same key (a shared cache serves them).
    std::string key() const;
};

/// `file`'s name relative to `base` (its file name alone when it does not lie below `base`).
std::string nameBelow(const std::string& file, const std::string& base);

/// The stamp of one file (size, mtime, sampled bytes); `light` samples fewer bytes (members of
/// long series). A file that cannot be read gets size 0 and sample 0.
SourceMember stampFile(const std::string& path, bool light = false);

/// What Dataset::streamStep tells of a step it streamed: a ParticleStep without its rows.
struct StreamedStep {
    std::size_t index = 0;
    double time = 0.0;
    glm::dvec3 origin{0.0};  ///< what every chunk's offsets are relative to
    std::size_t count = 0;   ///< positions kept (handed to the sink)
    std::size_t droppedNonFinite = 0;
    Bounds bounds;  ///< of the kept positions, in double
    std::vector<std::string> warnings;
};

/// A particle time series opened read-only from a path: detects the layout, answers
/// metadata questions without reading particles, and reads one step at a time.
///
/// Threads: every const member may be called from any thread. Reads are serialised by the
/// dataset's own lock (a second reader waits): Debian's HDF5 serialises every call under one
/// global lock anyway, so a second Dataset on the same file would gain nothing but handles.
/// Callers share one Dataset and keep their own ParticleStep buffers.
class Dataset {
  public:
    /// Opens `path` read-only: a file, or for layouts with one file per step (fileBased
    /// openPMD, PartType snapshots) also a folder or a pattern (`snap_*.hdf5`); a member file
    /// of such a series opens the whole series. Throws IngestError when the file cannot be
    /// opened, no layout matches (the message lists what was looked for), or a selection
    /// (species, group, part type) does not exist or does not belong to the layout.
    static Dataset open(const std::filesystem::path& path, const OpenOptions& options = {});

    Dataset(Dataset&&) noexcept;
    Dataset& operator=(Dataset&&) noexcept;
    ~Dataset();

    const std::filesystem::path& path() const noexcept;
    std::string layout() const;
    std::size_t stepCount() const;
    const StepInfo& step(std::size_t i) const;
    std::vector<AttributeInfo> attributes() const;
    /// How particles are matched across steps; Index when a step lacks ids.
    Identity identity() const;
    std::optional<double> seedVolume() const;
    std::vector<std::pair<std::string, std::string>> properties() const;
    /// Scan warnings, plus the identity warning when counts differ without ids.
    std::vector<std::string> warnings() const;
    SourceIdentity source() const;
    /// Every file the steps are read from (the file itself, or each member of a series).
    std::vector<std::string> files() const;

    /// Reads step `i`: positions, ids and only the requested attributes. Throws IngestError.
    ParticleStep readStep(std::size_t i, const ReadRequest& request = {}) const;
    /// Same, reusing the buffers of `into` (a step read earlier): what a streaming reader
    /// does to avoid fresh pages per step.
    void readStep(std::size_t i, const ReadRequest& request, ParticleStep& into) const;
    /// Reads step `i`'s positions only, in chunks of at most 2^16 rows handed to `sink` in row
    /// order, never holding the step: memory is one chunk, so the read cap does not apply.
    /// What bounded-memory bakes and extents read steps larger than memory through. The sink
    /// runs under the dataset's read lock: it must not read from this dataset. Throws
    /// IngestError.
    StreamedStep streamStep(std::size_t i, const StepChunkSink& sink) const;
    /// Bounds of the first step's finite positions (read once, then remembered).
    Bounds firstStepBounds() const;
    /// The first step's robust extent (Extent.h: the box holding most particles, and the
    /// outliers beyond it), from the same one read as firstStepBounds.
    Extent firstStepExtent() const;
    /// Whether the first step's extent is known without a read (computed, or provided).
    bool knowsFirstStepExtent() const;
    /// Gives the first step's extent recorded earlier for this same source (the disk cache
    /// keeps it: a baked sequence plans without reading its first step).
    void provideFirstStepExtent(Extent extent) const;
    /// Step `i`'s robust extent (Extent.h), not remembered: one read of the step, or two
    /// streamed passes for steps above OpenOptions::streamExtentAboveRows.
    Extent stepExtent(std::size_t i) const;
    /// Bounds over all steps (reads every step's positions; steps that fail are skipped and
    /// listed in `failed`).
    Bounds allStepsBounds(std::vector<std::string>* failed = nullptr) const;

  private:
    struct Impl;
    explicit Dataset(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

/// Why the steps that cannot be read cannot be, one line per kind of problem (problems that
/// differ only in numbers are one kind): "step 3 (/Step#3): REASON (and 7 more steps like
/// it)", in step order. Empty when every step is readable.
std::vector<std::string> mergedStepProblems(const Dataset& dataset);
/// Throws IngestError when no step can be read (or there is none), giving the merged
/// reasons: commands that need particles say why there are none.
void requireReadableStep(const Dataset& dataset);

/// Half the machine's physical memory (4 GiB when it cannot be read): the default read cap and
/// grid limit.
std::size_t halfThePhysicalMemory();

}  // namespace plume::ingest
