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
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "plume/Bytes.h"
#include "plume/ProcessMemory.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/H5PartWriter.h"
#include "plume/ingest/Reader.h"

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// CPU seconds of the process (every thread: plume's read helper too). On a loaded machine a
// read's wall time includes the time other processes had the cores; its CPU time does not.
double cpuNow() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}
double gCpu = 0;      // CPU seconds of the last timed read
bool gWrong = false;  // a read gave something else than written: exit 1 (the smoke test)

// --keep-open: both sides read from a file opened once, outside the timed region (the raw
// peer's H5Fopen, plume's Dataset::open with its layout detection and metadata scan), as a
// viewer reads step after step of one series. Otherwise each read opens and closes.
bool gKeepOpen = false;
struct KeptFile {
    std::string path;
    hid_t file = -1;
    std::optional<plume::ingest::Dataset> dataset;
};
KeptFile gKept;

void keep(const std::string& path) {
    if (gKept.path == path) return;
    if (gKept.file >= 0) H5Fclose(gKept.file);
    gKept.dataset.reset();
    gKept.path = path;
    gKept.file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    gKept.dataset.emplace(plume::ingest::Dataset::open(path));
}
void releaseKept() {  // before HDF5's own atexit teardown
    if (gKept.file >= 0) H5Fclose(gKept.file);
    gKept = KeptFile{};
}
hid_t openRaw(const std::string& path) {
    if (!gKeepOpen) return H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    keep(path);
    return gKept.file;
}
void closeRaw(hid_t f) {
    if (!gKeepOpen) H5Fclose(f);
}
void readPlume(const std::string& path, const plume::ingest::ReadRequest& request,
               plume::ingest::ParticleStep& step) {
    if (gKeepOpen) {
        keep(path);
        return gKept.dataset->readStep(0, request, step);
    }
    plume::ingest::Dataset::open(path).readStep(0, request, step);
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
        for (int c = 0; c < 3; ++c)
            xyz[3 * i + std::size_t(c)] = rnd(), vel[3 * i + std::size_t(c)] = rnd() - 0.5f;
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
    const double t0 = now(), c0 = cpuNow();
    if (fresh) out = RawStep{};
    out.x.resize(n), out.y.resize(n), out.z.resize(n), out.speed.resize(n), out.id.resize(n);
    const hid_t f = openRaw(path);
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
    closeRaw(f);
    const double t = now() - t0;
    gCpu = cpuNow() - c0;
    if (out.id[n - 1] != std::int64_t(n - 1)) gWrong = true, std::printf("unexpected data\n");
    return t;
}

// The raw C API asked for what plume gives, interleaved rows: HDF5 scatters x, y, z into
// xyz[3i + a] through a strided memory selection, then one pass subtracts an origin in place
// (issue 15 item 4 asked whether that makes the conversion an in-place pass). Positions only.
double rawStridedRead(const std::string& path, std::size_t n, std::vector<float>& xyz) {
    const double t0 = now(), c0 = cpuNow();
    xyz.resize(3 * n);
    const hid_t f = openRaw(path);
    const hsize_t total = 3 * hsize_t(n);
    const hid_t mem = H5Screate_simple(1, &total, nullptr);
    const char* axes[3] = {"x", "y", "z"};
    for (hsize_t a = 0; a < 3; ++a) {
        const hsize_t stride = 3, count = n, block = 1;
        H5Sselect_hyperslab(mem, H5S_SELECT_SET, &a, &stride, &count, &block);
        const hid_t d = H5Dopen2(f, (std::string("/Step#0/") + axes[a]).c_str(), H5P_DEFAULT);
        H5Dread(d, H5T_NATIVE_FLOAT, mem, H5S_ALL, H5P_DEFAULT, xyz.data());
        H5Dclose(d);
    }
    H5Sclose(mem);
    closeRaw(f);
    for (float& v : xyz) v -= 0.5f;
    const double t = now() - t0;
    gCpu = cpuNow() - c0;
    return t;
}

// Ours: open the Dataset (layout detection and metadata scan included) and read the step.
double plumeRead(const std::string& path, std::size_t n, plume::ingest::ParticleStep& step,
                 bool fresh) {
    const double t0 = now(), c0 = cpuNow();
    if (fresh) step = plume::ingest::ParticleStep{};
    readPlume(path, {.ids = true, .attributes = {"speed"}}, step);
    const double t = now() - t0;
    gCpu = cpuNow() - c0;
    if (step.count() != n) gWrong = true, std::printf("unexpected count\n");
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

// Issue 3: one step of each further layout, as its writers lay it out, against the raw C API
// reading the same datasets as stored into plain arrays.
struct LayoutCase {
    std::string read;                      // what both sides read
    std::vector<std::string> datasets;     // for the raw peer
    std::vector<hid_t> memTypes;           // as stored: no conversion in the peer
    std::vector<std::size_t> bytesPerRow;  // of each dataset
    std::string attribute;                 // the one attribute plume reads
};

void writeAttribute(hid_t loc, const char* name, double value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(loc, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
    H5Aclose(a), H5Sclose(space);
}

void writeString(hid_t loc, const char* name, const std::string& value) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size());
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, value.data());
    H5Aclose(a), H5Sclose(space), H5Tclose(type);
}

// Writes a dataset; `record` adds it to what the peer reads. Returns it open (for attributes).
hid_t writeDataset(hid_t file, LayoutCase* record, const std::string& path, hid_t fileType,
                   hid_t memType, std::size_t bytesPerRow, const void* data,
                   std::vector<hsize_t> dims) {
    const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    const hid_t space = H5Screate_simple(int(dims.size()), dims.data(), nullptr);
    const hid_t d = H5Dcreate2(file, path.c_str(), fileType, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Sclose(space), H5Pclose(lcpl);
    if (record) {
        record->datasets.push_back(path);
        record->memTypes.push_back(memType);
        record->bytesPerRow.push_back(bytesPerRow);
    }
    return d;
}

// Writes `layout` with n particles: float32 positions, uint64 ids and one float32 attribute;
// openPMD as PIConGPU writes it (in-cell float32 positions plus int32 cell offsets, unitSI =
// the cell size), so its figure includes the unit transform.
LayoutCase writeLayout(const std::string& layout, const std::string& path, std::size_t n) {
    std::vector<float> xyz(3 * n), cell(n), attr(n);
    std::vector<std::int32_t> offset(n);
    std::vector<std::uint64_t> ids(n);
    std::uint64_t s = 88172645463325252ull;
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
            s ^= s << 13, s ^= s >> 7, s ^= s << 17;
            xyz[3 * i + std::size_t(c)] = float(s >> 40) / float(1 << 24);
        }
        cell[i] = xyz[3 * i], offset[i] = std::int32_t(i % 4096), attr[i] = float(i % 97);
        ids[n - 1 - i] = i;  // reversed, as a writer after a sort might leave them
    }
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    LayoutCase c;
    auto add = [&](const std::string& p, hid_t fileType, hid_t memType, std::size_t bytes,
                   const void* data, std::vector<hsize_t> dims) {
        return writeDataset(f, &c, p, fileType, memType, bytes, data, std::move(dims));
    };
    const double zero = 0;
    if (layout == "openPMD") {
        c.read = "position f32 x3 + positionOffset i32 x3, id, weighting";
        c.attribute = "weighting";
        writeString(f, "openPMD", "1.1.0");
        writeString(f, "basePath", "/data/%T/");
        writeString(f, "iterationEncoding", "groupBased");
        writeString(f, "iterationFormat", "/data/%T/");
        writeString(f, "particlesPath", "particles/");
        const std::string sp = "/data/0/particles/e/";
        for (const char* axis : {"x", "y", "z"}) {
            hid_t d =
                add(sp + "position/" + axis, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 4, cell.data(), {n});
            writeAttribute(d, "unitSI", 1e-6), H5Dclose(d);
            d = add(sp + "positionOffset/" + axis, H5T_STD_I32LE, H5T_NATIVE_INT32, 4,
                    offset.data(), {n});
            writeAttribute(d, "unitSI", 1e-6), H5Dclose(d);
        }
        H5Dclose(add(sp + "id", H5T_STD_U64LE, H5T_NATIVE_UINT64, 8, ids.data(), {n}));
        H5Dclose(add(sp + "weighting", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 4, attr.data(), {n}));
        const hid_t it = H5Gopen2(f, "/data/0", H5P_DEFAULT);
        writeAttribute(it, "time", 0.0), writeAttribute(it, "timeUnitSI", 1.0);
        H5Gclose(it);
    } else if (layout == "H5MD") {
        c.read = "position/value f32 [1][N][3], id/value u64, energy/value f32";
        c.attribute = "energy";
        H5Gclose(H5Gcreate2(f, "/h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
        const std::string g = "/particles/all/";
        H5Dclose(
            add(g + "position/value", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 12, xyz.data(), {1, n, 3}));
        H5Dclose(writeDataset(f, nullptr, g + "position/time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 8,
                              &zero, {1}));
        H5Dclose(add(g + "id/value", H5T_STD_U64LE, H5T_NATIVE_UINT64, 8, ids.data(), {1, n}));
        H5Dclose(add(g + "energy/value", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 4, attr.data(), {1, n}));
    } else {
        c.read = "Coordinates f32 (N,3), ParticleIDs u64, Masses f32";
        c.attribute = "Masses";
        const hid_t g = H5Gcreate2(f, "/Header", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        writeAttribute(g, "Time", 1.0);
        H5Gclose(g);
        H5Dclose(add("/PartType1/Coordinates", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 12, xyz.data(),
                     {n, 3}));
        H5Dclose(
            add("/PartType1/ParticleIDs", H5T_STD_U64LE, H5T_NATIVE_UINT64, 8, ids.data(), {n}));
        H5Dclose(add("/PartType1/Masses", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 4, attr.data(), {n}));
    }
    H5Fclose(f);
    return c;
}

// The peer for one layout: open, read every dataset as stored into kept buffers, close.
double rawLayoutRead(const std::string& path, const LayoutCase& c, std::size_t n,
                     std::vector<std::vector<char>>& buffers) {
    const double t0 = now(), c0 = cpuNow();
    buffers.resize(c.datasets.size());
    const hid_t f = openRaw(path);
    for (std::size_t k = 0; k < c.datasets.size(); ++k) {
        buffers[k].resize(n * c.bytesPerRow[k]);
        const hid_t d = H5Dopen2(f, c.datasets[k].c_str(), H5P_DEFAULT);
        H5Dread(d, c.memTypes[k], H5S_ALL, H5S_ALL, H5P_DEFAULT, buffers[k].data());
        H5Dclose(d);
    }
    closeRaw(f);
    const double t = now() - t0;
    gCpu = cpuNow() - c0;
    return t;
}

// The openPMD peer made to give what plume gives, positions in memory: after the read as
// stored, x = position * unitSI + positionOffset * unitSI per axis (float64, the plain loop a
// C API user writes), into kept buffers. `buffers` holds the datasets in writeLayout's order.
double rawOpenPmdPositions(const std::string& path, const LayoutCase& c, std::size_t n,
                           std::vector<std::vector<char>>& buffers,
                           std::vector<std::vector<double>>& xyz) {
    const double t0 = now(), c0 = cpuNow();
    rawLayoutRead(path, c, n, buffers);
    xyz.resize(3);
    for (std::size_t a = 0; a < 3; ++a) {
        xyz[a].resize(n);
        const auto* p = reinterpret_cast<const float*>(buffers[2 * a].data());
        const auto* o = reinterpret_cast<const std::int32_t*>(buffers[2 * a + 1].data());
        for (std::size_t i = 0; i < n; ++i) xyz[a][i] = double(p[i]) * 1e-6 + double(o[i]) * 1e-6;
    }
    const double t = now() - t0;
    gCpu = cpuNow() - c0;
    return t;
}

double plumeLayoutRead(const std::string& path, const LayoutCase& c, std::size_t n,
                       plume::ingest::ParticleStep& step) {
    const double t0 = now(), c0 = cpuNow();
    readPlume(path, {.ids = true, .attributes = {c.attribute}}, step);
    const double t = now() - t0;
    gCpu = cpuNow() - c0;
    if (step.count() != n || !step.idsFromFile)
        gWrong = true, std::printf("unexpected step in %s\n", path.c_str());
    return t;
}

void benchLayouts(const std::string& dir, std::size_t n, int repeats) {
    std::printf(
        "\nper layout (issue 3): %zu particles, warm page cache, buffers reused, "
        "median of %d\n",
        n, repeats);
    std::printf("%-9s %-56s %7s %9s %9s %7s %7s %8s %8s %7s\n", "layout",
                "datasets read (both sides)", "MB", "raw ms", "plume ms", "ratio", "best",
                "raw cpu", "pl. cpu", "cpu");
    for (const char* layout : {"openPMD", "H5MD", "PartType"}) {
        const std::string path = dir + "/plume-bench-read-" + layout + ".h5";
        const LayoutCase c = writeLayout(layout, path, n);
        double bytes = 0;
        for (std::size_t b : c.bytesPerRow) bytes += double(b) * double(n);
        std::vector<std::vector<char>> raw;
        plume::ingest::ParticleStep ours;
        rawLayoutRead(path, c, n, raw), plumeLayoutRead(path, c, n, ours);  // warm up
        std::vector<double> tr, tp, cr, cp;
        for (int r = 0; r < repeats; ++r) {
            tr.push_back(rawLayoutRead(path, c, n, raw)), cr.push_back(gCpu);
            tp.push_back(plumeLayoutRead(path, c, n, ours)), cp.push_back(gCpu);
        }
        const double mr = median(tr), mp = median(tp);
        const double br = *std::min_element(tr.begin(), tr.end());
        const double bp = *std::min_element(tp.begin(), tp.end());
        const double mcr = median(cr), mcp = median(cp);
        std::printf("%-9s %-56s %7.1f %9.2f %9.2f %7.3f %7.3f %8.2f %8.2f %7.3f\n", layout,
                    c.read.c_str(), bytes / 1e6, mr * 1e3, mp * 1e3, mr / mp, br / bp, mcr * 1e3,
                    mcp * 1e3, mcr / mcp);
        if (std::string(layout) == "openPMD") {  // the peer with positions in memory, too
            std::vector<std::vector<double>> xyz;
            std::vector<double> tx, cx;
            rawOpenPmdPositions(path, c, n, raw, xyz);  // warm up
            for (int r = 0; r < repeats; ++r)
                tx.push_back(rawOpenPmdPositions(path, c, n, raw, xyz)), cx.push_back(gCpu);
            const double mx = median(tx), bx = *std::min_element(tx.begin(), tx.end());
            std::printf("%-9s %-56s %7.1f %9.2f %9.2f %7.3f %7.3f %8.2f %8.2f %7.3f\n", "openPMD",
                        "  peer + SI positions (f64 x,y,z), plume's as above", bytes / 1e6,
                        mx * 1e3, mp * 1e3, mx / mp, bx / bp, median(cx) * 1e3, mcp * 1e3,
                        median(cx) / mcp);
        }
        std::filesystem::remove(path);
    }
}

// Issue 15: what StepAssembler::ids costs at n ids (compaction and the duplicate count),
// ordered as writers store them, reversed, and shuffled; with the order the readers now note
// per chunk (readIdChunks), and without it (the pass ids() makes on its own).
void benchIds(std::size_t n, int repeats) {
    std::printf("\nduplicate-id count (StepAssembler::ids), %zu ids, median of %d\n", n, repeats);
    std::vector<std::int64_t> base(n);
    for (std::size_t i = 0; i < n; ++i) base[i] = std::int64_t(i);
    std::vector<float> xyz(3 * n, 0.5f);
    for (const char* order : {"increasing", "reversed", "shuffled"}) {
        std::vector<std::int64_t> ids = base;
        if (order[0] == 'r') std::reverse(ids.begin(), ids.end());
        if (order[0] == 's') {
            std::uint64_t s = 1;
            for (std::size_t i = n - 1; i > 0; --i) {
                s ^= s << 13, s ^= s >> 7, s ^= s << 17;
                std::swap(ids[i], ids[s % (i + 1)]);
            }
        }
        double ms[2];
        for (int known = 0; known < 2; ++known) {
            std::vector<double> t;
            for (int r = 0; r < repeats; ++r) {
                plume::ingest::StepAssembler a(0, 0.0, n, "bench");
                a.positions(0, xyz.data(), xyz.data() + n, xyz.data() + 2 * n, n);
                std::vector<std::int64_t> copy = ids;
                const double t0 = now();
                plume::ingest::StepAssembler::IdOrder o;
                if (known) {  // what readIdChunks notes, chunk by chunk, as the ids arrive
                    o.lo = 0, o.hi = std::int64_t(n - 1);
                    o.increasing = order[0] == 'i', o.decreasing = order[0] == 'r';
                }
                a.ids(std::move(copy), 0, known ? &o : nullptr);
                t.push_back(now() - t0);
                if (a.finish().duplicateIds != 0)
                    gWrong = true, std::printf("unexpected duplicates\n");
            }
            ms[known] = median(t) * 1e3;
        }
        std::printf("%-11s own pass %8.2f ms   order noted at read %8.2f ms\n", order, ms[0],
                    ms[1]);
    }
}

// --profile LAYOUT --side plume|raw: only that side's reads of that layout, `repeats` times,
// warm and with buffers reused, for `perf record` (nothing else runs, so the profile is
// that read's alone). Prints the median.
int profile(const std::string& dir, const std::string& layout, const std::string& side,
            std::size_t n, int repeats) {
    const bool h5part = layout == "H5Part";
    const std::string path = dir + "/plume-bench-read-profile-" + layout + ".h5";
    LayoutCase c;
    if (h5part)
        writeInput(path, n);
    else
        c = writeLayout(layout, path, n);
    RawStep raw;
    std::vector<std::vector<char>> buffers;
    plume::ingest::ParticleStep ours;
    std::vector<double> t, cpu;
    for (int r = 0; r <= repeats; ++r) {  // the first warms the page cache and the buffers
        double s = 0;
        if (side == "raw")
            s = h5part ? rawRead(path, n, raw, false) : rawLayoutRead(path, c, n, buffers);
        else
            s = h5part ? plumeRead(path, n, ours, false) : plumeLayoutRead(path, c, n, ours);
        if (r > 0) t.push_back(s), cpu.push_back(gCpu);
    }
    std::printf(
        "%s %s, %zu particles, %d reads: wall median %.2f ms, best %.2f ms; CPU median %.2f ms\n",
        layout.c_str(), side.c_str(), n, repeats, median(t) * 1e3,
        *std::min_element(t.begin(), t.end()) * 1e3, median(cpu) * 1e3);
    releaseKept();
    std::filesystem::remove(path);
    return gWrong ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Read throughput of one H5Part step: plume vs the raw HDF5 C API"};
    std::size_t n = 1000000;
    int repeats = 9;
    std::string dir = std::filesystem::temp_directory_path().string();
    app.add_option("--particles", n, "Particles in the step")->capture_default_str();
    app.add_option("--repeats", repeats, "Timed repetitions (median reported)")
        ->capture_default_str();
    app.add_option("--dir", dir, "Where to write the input file")->capture_default_str();
    std::string profileLayout, side = "plume";
    app.add_option("--profile", profileLayout,
                   "Only read this layout (H5Part, openPMD, H5MD, PartType), for perf record")
        ->check(CLI::IsMember({"H5Part", "openPMD", "H5MD", "PartType"}));
    app.add_option("--side", side, "With --profile: whose reads")
        ->check(CLI::IsMember({"plume", "raw"}))
        ->capture_default_str();
    app.add_flag("--keep-open", gKeepOpen,
                 "Open each file once, outside the timed reads (both sides): the cost of a "
                 "step read in a series already open");
    CLI11_PARSE(app, argc, argv);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (!profileLayout.empty()) return profile(dir, profileLayout, side, n, repeats);

    const std::string path = dir + "/plume-bench-read-" + std::to_string(n) + ".h5part";
    writeInput(path, n);
    const double bytes = double(n) * (3 * 4 + 8 + 4);  // x, y, z, id, speed as stored
    RawStep raw;
    plume::ingest::ParticleStep ours;
    rawRead(path, n, raw, false), plumeRead(path, n, ours, false);  // warm the page cache
    std::vector<double> t[6];            // raw/plume: reused, fresh buffers, cold cache (reused)
    std::vector<double> cpu[2];          // CPU time of the reused reads
    for (int r = 0; r < repeats; ++r) {  // interleaved, so drift hits all alike
        t[0].push_back(rawRead(path, n, raw, false)), cpu[0].push_back(gCpu);
        t[1].push_back(plumeRead(path, n, ours, false)), cpu[1].push_back(gCpu);
        t[2].push_back(rawRead(path, n, raw, true));
        t[3].push_back(plumeRead(path, n, ours, true));
        dropFromCache(path);
        t[4].push_back(rawRead(path, n, raw, false));
        dropFromCache(path);
        t[5].push_back(plumeRead(path, n, ours, false));
    }
    std::printf(
        "particles %zu, datasets x,y,z,id,speed = %.1f MB as stored, median of %d, "
        "warm page cache\n",
        n, bytes / 1e6, repeats);
    const char* names[6] = {"raw HDF5, buffers reused", "plume, buffers reused",
                            "raw HDF5, fresh buffers",  "plume, fresh buffers",
                            "raw HDF5, cold cache",     "plume, cold cache"};
    double m[6];
    for (int k = 0; k < 6; ++k) {
        m[k] = median(t[k]);
        std::printf("%-26s %8.2f ms  %8.0f MB/s\n", names[k], m[k] * 1e3, bytes / m[k] / 1e6);
    }
    std::printf("ratio plume/raw, reused   %8.3f  (throughput; goal >= 0.9)\n", m[0] / m[1]);
    std::printf(
        "  best of each, reused    %8.3f  (the fastest of %d: less sensitive to load)\n",
        *std::min_element(t[0].begin(), t[0].end()) / *std::min_element(t[1].begin(), t[1].end()),
        repeats);
    std::printf("CPU time, reused          raw %.2f ms, plume %.2f ms (all threads): ratio %.3f\n",
                median(cpu[0]) * 1e3, median(cpu[1]) * 1e3, median(cpu[0]) / median(cpu[1]));
    {
        std::vector<float> xyz;
        std::vector<double> ts, cs;
        rawStridedRead(path, n, xyz);  // warm up
        for (int r = 0; r < std::min(repeats, 5); ++r)
            ts.push_back(rawStridedRead(path, n, xyz)), cs.push_back(gCpu);
        std::printf(
            "raw HDF5 interleaving x,y,z itself (strided memory selection + in-place origin, "
            "positions only): %.2f ms, CPU %.2f ms (median of %zu)\n",
            median(ts) * 1e3, median(cs) * 1e3, ts.size());
    }
    std::printf("ratio plume/raw, fresh    %8.3f\n", m[2] / m[3]);
    std::printf("ratio plume/raw, cold     %8.3f\n", m[4] / m[5]);
    std::printf("peak RSS                  %8.1f MiB\n",
                plume::toMiB(double(plume::peakResidentBytes())));
    std::filesystem::remove(path);
    benchLayouts(dir, n, repeats);
    benchIds(n, repeats);
    releaseKept();
    return gWrong ? 1 : 0;
}
