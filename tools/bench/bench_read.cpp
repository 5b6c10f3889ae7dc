// SPDX-License-Identifier: MIT
// Read throughput: Dataset::readStep of one H5Part step versus the raw HDF5 C API reading
// the same datasets into plain arrays, in the same run, warm page cache. The peer is the
// floor any reader pays; the ratio is what our conversion to origin + float offsets, the
// NaN filtering and the metadata checks cost. (This driver includes hdf5.h for the peer.)
#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/H5PartWriter.h"

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::size_t peakRssKiB() {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    char line[256];
    std::size_t kib = 0;
    while (f && std::fgets(line, sizeof line, f))
        if (std::sscanf(line, "VmHWM: %zu kB", &kib) == 1) break;
    if (f) std::fclose(f);
    return kib;
}

void writeInput(const std::string& path, std::size_t n) {
    std::vector<float> xyz(3 * n), speed(n), vel(3 * n);
    std::vector<std::int64_t> ids(n);
    std::uint64_t s = 88172645463325252ull;
    auto rnd = [&s] {
        s ^= s << 13, s ^= s >> 7, s ^= s << 17;
        return float(s >> 40) / float(1 << 24);
    };
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) xyz[3 * i + std::size_t(c)] = rnd(), vel[3 * i + std::size_t(c)] = rnd() - 0.5f;
        speed[i] = rnd();
        ids[i] = std::int64_t(i);
    }
    plume::ingest::H5PartWriter w(path);
    const plume::ingest::H5PartWriter::Field fields[] = {{"speed", 1, speed}, {"velocity", 3, vel}};
    w.writeStep(0, 0.0, std::span<const float>(xyz), ids, fields);
    w.commit();
}

// Output buffers of one step, as stored: x, y, z, id, speed (24 B per particle).
struct RawStep {
    std::vector<float> x, y, z, speed;
    std::vector<std::int64_t> id;
};

// The peer: open, read x, y, z, id, speed as stored (float32, int64) into `out`, close.
// `out` is either fresh (allocated inside the timed region) or kept from the last call.
double rawRead(const std::string& path, std::size_t n, RawStep& out, bool fresh) {
    const double t0 = now();
    if (fresh) out = RawStep{};
    out.x.resize(n), out.y.resize(n), out.z.resize(n), out.speed.resize(n), out.id.resize(n);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    auto read = [&](const char* name, hid_t type, void* dst) {
        const hid_t d = H5Dopen2(f, (std::string("/Step#0/") + name).c_str(), H5P_DEFAULT);
        H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, dst);
        H5Dclose(d);
    };
    read("x", H5T_NATIVE_FLOAT, out.x.data());
    read("y", H5T_NATIVE_FLOAT, out.y.data());
    read("z", H5T_NATIVE_FLOAT, out.z.data());
    read("id", H5T_NATIVE_INT64, out.id.data());
    read("speed", H5T_NATIVE_FLOAT, out.speed.data());
    H5Fclose(f);
    const double t = now() - t0;
    if (out.id[n - 1] != std::int64_t(n - 1)) std::printf("unexpected data\n");
    return t;
}

// Ours: open the Dataset (layout detection and metadata scan included) and read the step.
double plumeRead(const std::string& path, std::size_t n, plume::ingest::ParticleStep& step,
                 bool fresh) {
    const double t0 = now();
    if (fresh) step = plume::ingest::ParticleStep{};
    const auto ds = plume::ingest::Dataset::open(path);
    ds.readStep(0, {.ids = true, .attributes = {"speed"}}, step);
    const double t = now() - t0;
    if (step.count() != n) std::printf("unexpected count\n");
    return t;
}

// Evicts the file's pages from the page cache, so the next read comes from the disk.
void dropFromCache(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd >= 0) {
        ::fdatasync(fd);
        ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
        ::close(fd);
    }
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Read throughput of one H5Part step: plume vs the raw HDF5 C API"};
    std::size_t n = 1000000;
    int repeats = 9;
    std::string dir = std::filesystem::temp_directory_path().string();
    app.add_option("--particles", n, "Particles in the step")->capture_default_str();
    app.add_option("--repeats", repeats, "Timed repetitions (median reported)")->capture_default_str();
    app.add_option("--dir", dir, "Where to write the input file")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);

    const std::string path = dir + "/plume-bench-read-" + std::to_string(n) + ".h5part";
    writeInput(path, n);
    const double bytes = double(n) * (3 * 4 + 8 + 4);  // x, y, z, id, speed as stored
    RawStep raw;
    plume::ingest::ParticleStep ours;
    rawRead(path, n, raw, false), plumeRead(path, n, ours, false);  // warm the page cache
    std::vector<double> t[6];  // raw/plume: reused, fresh buffers, cold cache (reused)
    for (int r = 0; r < repeats; ++r) {  // interleaved, so drift hits all alike
        t[0].push_back(rawRead(path, n, raw, false));
        t[1].push_back(plumeRead(path, n, ours, false));
        t[2].push_back(rawRead(path, n, raw, true));
        t[3].push_back(plumeRead(path, n, ours, true));
        dropFromCache(path);
        t[4].push_back(rawRead(path, n, raw, false));
        dropFromCache(path);
        t[5].push_back(plumeRead(path, n, ours, false));
    }
    std::printf("particles %zu, datasets x,y,z,id,speed = %.1f MB as stored, median of %d, "
                "warm page cache\n", n, bytes / 1e6, repeats);
    const char* names[6] = {"raw HDF5, buffers reused", "plume, buffers reused",
                            "raw HDF5, fresh buffers",  "plume, fresh buffers",
                            "raw HDF5, cold cache",     "plume, cold cache"};
    double m[6];
    for (int k = 0; k < 6; ++k) {
        m[k] = median(t[k]);
        std::printf("%-26s %8.2f ms  %8.0f MB/s\n", names[k], m[k] * 1e3, bytes / m[k] / 1e6);
    }
    std::printf("ratio plume/raw, reused   %8.3f  (throughput; goal >= 0.9)\n", m[0] / m[1]);
    std::printf("ratio plume/raw, fresh    %8.3f\n", m[2] / m[3]);
    std::printf("ratio plume/raw, cold     %8.3f\n", m[4] / m[5]);
    std::printf("peak RSS                  %8.1f MiB\n", double(peakRssKiB()) / 1024);
    std::filesystem::remove(path);
    return 0;
}
