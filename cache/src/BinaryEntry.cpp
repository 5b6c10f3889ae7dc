// SPDX-License-Identifier: MIT
#include "BinaryEntry.h"

#include <cerrno>
#include <cstdio>

#include "AtomicFile.h"
#include "plume/Hash.h"

namespace plume::cache {

void writeEntry(const std::filesystem::path& path, const char (&magic)[8], const std::string& payload) {
    std::string bytes(magic, sizeof magic);
    bytes += payload;
    const std::uint64_t sum = fnv1a(bytes.data(), bytes.size());
    bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    publishAtomically(path, [&](const std::filesystem::path& tmp) {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) throw plume::Error(std::string("cannot create: ") + std::strerror(errno));
        const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
        if (std::fclose(f) != 0 || !ok) throw plume::Error("short write");
    });
}

std::string readEntry(const std::filesystem::path& path, const char (&magic)[8]) {
    const std::string bytes = readSmallFile(path);
    if (bytes.size() < sizeof magic + 8 || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
        throw plume::Error("not an entry of this kind (or missing)");
    std::uint64_t sum;
    std::memcpy(&sum, bytes.data() + bytes.size() - 8, 8);
    if (sum != fnv1a(bytes.data(), bytes.size() - 8)) throw plume::Error("checksum mismatch (the file is damaged)");
    return bytes.substr(sizeof magic, bytes.size() - sizeof magic - 8);
}

}  // namespace plume::cache
