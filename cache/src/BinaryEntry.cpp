// SPDX-License-Identifier: MIT
#include "BinaryEntry.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>

#include "AtomicFile.h"
#include "plume/Hash.h"

namespace plume::cache {

namespace {

constexpr char kMagic[8] = {'P', 'L', 'U', 'M', 'E', 'E', 'N', 'V'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kTrailerBytes = 48;
constexpr std::uint64_t kMaxMetaBytes = 1u << 20;

struct Trailer {
    char magic[8];
    std::uint32_t version, kind;
    std::uint64_t payloadBytes, metaBytes, payloadSum, headerSum;
};
static_assert(sizeof(Trailer) == kTrailerBytes, "the trailer is 48 bytes on disk");

std::uint64_t payloadChecksum(std::string_view bytes) {
    WordHash h;
    const std::size_t words = bytes.size() / 8;
    if (words) {
        // In chunks through an aligned buffer: the payload's start need not be 8-aligned.
        std::uint64_t buf[512];
        for (std::size_t w = 0; w < words; w += 512) {
            const std::size_t n = std::min<std::size_t>(512, words - w);
            std::memcpy(buf, bytes.data() + 8 * w, 8 * n);
            h.add(buf, n);
        }
    }
    std::uint64_t tail = 0;
    std::memcpy(&tail, bytes.data() + 8 * words, bytes.size() - 8 * words);
    h.add(tail);
    h.add(std::uint64_t(bytes.size()));
    return h.value();
}

std::uint64_t headerChecksum(std::string_view meta, const Trailer& t) {
    return fnv1a(&t, offsetof(Trailer, headerSum), fnv1a(meta.data(), meta.size()));
}

const char* kindName(std::uint32_t k) {
    switch (EntryKind(k)) {
        case EntryKind::Density:
            return "density";
        case EntryKind::Gradient:
            return "gradient";
        case EntryKind::Occlusion:
            return "ambient occlusion";
        case EntryKind::Arrows:
            return "arrows";
        case EntryKind::Bricks:
            return "playback bricks";
        case EntryKind::Preview:
            return "preview";
        case EntryKind::Extent:
            return "step extent";
        case EntryKind::Tile:
            return "slab of a step baked across ranks";
    }
    return "unknown";
}

/// Checks the trailer against the file's size and kind; the meta's checksum needs the meta.
Trailer parseTrailer(const char* end, std::uint64_t fileSize, EntryKind kind) {
    if (fileSize < kTrailerBytes)
        throw plume::Error("truncated, or written by an older Plume (no envelope)");
    Trailer t;
    std::memcpy(&t, end - kTrailerBytes, kTrailerBytes);
    if (std::memcmp(t.magic, kMagic, sizeof kMagic) != 0)
        throw plume::Error("no envelope: truncated, damaged or written by an older Plume");
    if (t.version != kVersion)
        throw plume::Error("envelope version " + std::to_string(t.version) + ", not " +
                           std::to_string(kVersion));
    if (t.kind != std::uint32_t(kind))
        throw plume::Error(std::string("holds ") + kindName(t.kind) + ", not " +
                           kindName(std::uint32_t(kind)));
    const std::uint64_t body = fileSize - kTrailerBytes;
    if (t.metaBytes > kMaxMetaBytes || t.payloadBytes > body ||
        t.metaBytes != body - t.payloadBytes)
        throw plume::Error("the lengths in its envelope do not match its size (damaged)");
    return t;
}

}  // namespace

std::string capped(std::string_view text, std::size_t max) {
    if (text.size() <= max) return std::string(text);
    return std::string(text.substr(0, max)) + "...";
}

std::size_t writeEntry(const std::filesystem::path& path, EntryKind kind, std::string_view payload,
                       std::string_view meta) {
    Trailer t{};
    std::memcpy(t.magic, kMagic, sizeof kMagic);
    t.version = kVersion;
    t.kind = std::uint32_t(kind);
    t.payloadBytes = payload.size();
    t.metaBytes = meta.size();
    t.payloadSum = payloadChecksum(payload);
    t.headerSum = headerChecksum(meta, t);
    publishAtomically(
        path, {payload, meta, std::string_view(reinterpret_cast<const char*>(&t), sizeof t)});
    return payload.size() + meta.size() + sizeof t;
}

EntryBytes readEntry(const std::filesystem::path& path, EntryKind kind) {
    std::optional<std::string> bytes = readWholeFile(path);
    if (!bytes) throw plume::Error("missing");
    const Trailer t = parseTrailer(bytes->data() + bytes->size(), bytes->size(), kind);
    const std::string_view meta(bytes->data() + t.payloadBytes, t.metaBytes);
    if (headerChecksum(meta, t) != t.headerSum)
        throw plume::Error("checksum mismatch in its metadata (damaged)");
    if (payloadChecksum(std::string_view(bytes->data(), t.payloadBytes)) != t.payloadSum)
        throw plume::Error("checksum mismatch (the file is damaged)");
    EntryBytes out;
    out.meta.assign(meta);
    bytes->resize(t.payloadBytes);
    out.payload = std::move(*bytes);
    return out;
}

std::string readEntryMeta(const std::filesystem::path& path, EntryKind kind) {
    const ReadOnlyFile file(path);
    if (file.fd() < 0) throw plume::Error("missing");
    const int fd = file.fd();
    const std::uint64_t size = file.size();
    char tail[kTrailerBytes] = {};
    if (size >= kTrailerBytes &&
        ::pread(fd, tail, kTrailerBytes, off_t(size - kTrailerBytes)) != ssize_t(kTrailerBytes))
        throw plume::Error("cannot read its envelope");
    const Trailer t = parseTrailer(tail + kTrailerBytes, size, kind);
    std::string meta(std::size_t(t.metaBytes), '\0');
    if (t.metaBytes &&
        ::pread(fd, meta.data(), meta.size(), off_t(t.payloadBytes)) != ssize_t(meta.size()))
        throw plume::Error("cannot read its metadata");
    if (headerChecksum(meta, t) != t.headerSum)
        throw plume::Error("checksum mismatch in its metadata (damaged)");
    return meta;
}

}  // namespace plume::cache
