// SPDX-License-Identifier: MIT
#include "ProgramCache.h"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>

#include "plume/Hash.h"

namespace plume::kernels::programcache {

namespace {

constexpr char kMagic[8] = {'P', 'L', 'U', 'M', 'E', 'C', 'L', 'B'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderSize = 8 + 4 + 8 + 8 + 8 + 8;

// Two independent 64-bit hashes of the key: a 128-bit name makes a collision implausible, and
// the header repeats them so a file copied under another name is still recognised as foreign.
std::array<std::uint64_t, 2> keyHash(std::string_view key) {
    return {fnv1a(key, kFnvOffsetPublished), fnv1a(key, 0x84222325cbf29ce4ull ^ key.size())};
}

void put(std::string& out, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint64_t get(std::string_view in, std::size_t at, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i)
        v |= std::uint64_t(static_cast<unsigned char>(in[at + std::size_t(i)])) << (8 * i);
    return v;
}

}  // namespace

std::filesystem::path directory() {
    if (const char* p = std::getenv("PLUME_CL_CACHE"); p && *p) return p;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        return std::filesystem::path(x) / "plume" / "opencl";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::filesystem::path(home) / ".cache" / "plume" / "opencl";
    return {};
}

std::string key(std::string_view source, std::string_view options, std::string_view deviceName,
                std::string_view driverVersion, std::string_view platformVersion) {
    std::string k;
    for (std::string_view part : {source, options, deviceName, driverVersion, platformVersion}) {
        k += std::to_string(part.size());
        k += ':';
        k += part;
    }
    return k;
}

std::string fileName(std::string_view key) {
    static constexpr char kHex[] = "0123456789abcdef";
    std::string name;
    for (std::uint64_t h : keyHash(key))
        for (int i = 15; i >= 0; --i) name.push_back(kHex[(h >> (4 * i)) & 0xf]);
    return name + ".clbin";
}

std::string encode(std::string_view key, std::string_view payload) {
    std::string out(kMagic, sizeof kMagic);
    put(out, kVersion, 4);
    for (std::uint64_t h : keyHash(key)) put(out, h, 8);
    put(out, payload.size(), 8);
    put(out, fnv1a(payload, kFnvOffsetPublished), 8);
    out.append(payload);
    return out;
}

std::optional<std::string> decode(std::string_view key, std::string_view bytes,
                                  std::string* problem) {
    auto fail = [&](const char* why) -> std::optional<std::string> {
        if (problem) *problem = why;
        return std::nullopt;
    };
    if (bytes.size() < kHeaderSize) return fail("shorter than the header");
    if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
        return fail("not a plume program cache entry");
    if (get(bytes, 8, 4) != kVersion) return fail("other entry format version");
    const auto h = keyHash(key);
    if (get(bytes, 12, 8) != h[0] || get(bytes, 20, 8) != h[1])
        return fail("entry for another key");
    const std::uint64_t size = get(bytes, 28, 8);
    if (size != bytes.size() - kHeaderSize) return fail("truncated or padded payload");
    const std::string_view payload = bytes.substr(kHeaderSize);
    if (fnv1a(payload, kFnvOffsetPublished) != get(bytes, 36, 8))
        return fail("payload checksum mismatch");
    return std::string(payload);
}

std::optional<std::string> readFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) return std::nullopt;
    return bytes;
}

std::string writeAtomically(const std::filesystem::path& path, std::string_view bytes) {
    static std::atomic<unsigned> counter{0};
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) return "cannot create " + path.parent_path().string() + ": " + ec.message();
    std::filesystem::path tmp = path;
    tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) {
            std::filesystem::remove(tmp, ec);
            return "cannot write " + tmp.string();
        }
    }
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        const std::string why = "cannot rename " + tmp.string() + ": " + ec.message();
        std::filesystem::remove(tmp, ec);
        return why;
    }
    return {};
}

}  // namespace plume::kernels::programcache
