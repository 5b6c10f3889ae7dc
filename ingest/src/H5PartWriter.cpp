// SPDX-License-Identifier: MIT
#include "plume/ingest/H5PartWriter.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <vector>

#include "H5.h"

namespace plume::ingest {

struct H5PartWriter::Impl {
    std::filesystem::path path, temp;
    h5::Handle file;
    bool committed = false;
    std::size_t chunkRows = 0;
    // The step begun by beginStep: its group, datasets, their kinds and row count.
    std::string openStep;
    h5::Handle openGroup;
    std::vector<h5::Handle> openColumns;
    std::vector<Column> openSpecs;
    std::size_t openRows = 0;

    [[noreturn]] void fail(const std::string& object, const std::string& reason) const {
        throw IngestError(path.string(), object, std::nullopt, reason);
    }

    template <class T>
    void writeColumn(hid_t group, const std::string& name, hid_t memType, hid_t fileType,
                     const T* data, std::size_t n, std::size_t stride, const std::string& where) {
        std::vector<T> column(n);
        for (std::size_t i = 0; i < n; ++i) column[i] = data[i * stride];
        h5::Handle ds = createDataset(group, name, fileType, n, where);
        if (n > 0 && H5Dwrite(ds.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, column.data()) < 0)
            fail(where + "/" + name, "cannot write dataset");
    }

    // A 1-D dataset of n rows: contiguous, or chunked by chunkRows (clamped to n).
    h5::Handle createDataset(hid_t group, const std::string& name, hid_t fileType, std::size_t n,
                             const std::string& where) const {
        const hsize_t dims = n;
        h5::Handle space(H5Screate_simple(1, &dims, nullptr));
        h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
        if (chunkRows > 0 && n > 0) {
            const hsize_t chunk = std::min<hsize_t>(chunkRows, n);
            if (!dcpl || H5Pset_chunk(dcpl.get(), 1, &chunk) < 0)
                fail(where + "/" + name, "cannot set the chunk size");
        }
        h5::Handle ds(H5Dcreate2(group, name.c_str(), fileType, space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT));
        if (!ds) fail(where + "/" + name, "cannot create dataset");
        return ds;
    }

    h5::Handle createStepGroup(std::size_t stepNumber, double time, std::string& name) {
        name = "/Step#" + std::to_string(stepNumber);
        h5::Handle group(
            H5Gcreate2(file.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
        if (!group) fail(name, "cannot create group (duplicate step number?)");
        h5::Handle scalar(H5Screate(H5S_SCALAR));
        h5::Handle attr(H5Acreate2(group.get(), "TimeValue", H5T_IEEE_F64LE, scalar.get(),
                                   H5P_DEFAULT, H5P_DEFAULT));
        if (!attr || H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &time) < 0)
            fail(name, "cannot write TimeValue");
        return group;
    }

    void endStep() {
        openColumns.clear();
        openSpecs.clear();
        openGroup.reset();
        openStep.clear();
        openRows = 0;
    }

    void writeRows(std::size_t column, std::size_t first, const void* values, std::size_t n,
                   bool int64) {
        if (column >= openColumns.size())
            fail(openStep, "internal: no column " + std::to_string(column) + " in the step begun");
        const std::string object = openStep + "/" + openSpecs[column].name;
        if (openSpecs[column].int64 != int64) fail(object, "internal: written with the wrong type");
        if (first > openRows || n > openRows - first)
            fail(object, "internal: rows " + std::to_string(first) + "+" + std::to_string(n) +
                             " beyond its " + std::to_string(openRows));
        if (n == 0) return;
        const hid_t ds = openColumns[column].get();
        h5::Handle fileSpace(H5Dget_space(ds));
        const hsize_t start = first, count = n;
        h5::Handle memSpace(H5Screate_simple(1, &count, nullptr));
        if (!fileSpace ||
            H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) <
                0 ||
            H5Dwrite(ds, int64 ? H5T_NATIVE_INT64 : H5T_NATIVE_FLOAT, memSpace.get(),
                     fileSpace.get(), H5P_DEFAULT, values) < 0)
            fail(object, "cannot write rows");
    }

    template <class Coord>
    void writeStep(std::size_t stepNumber, double time, std::span<const Coord> xyz,
                   std::span<const std::int64_t> ids, std::span<const Field> fields, hid_t memType,
                   hid_t fileType) {
        endStep();
        const std::string stepName = "/Step#" + std::to_string(stepNumber);
        if (xyz.size() % 3 != 0) fail(stepName, "positions are not a multiple of 3");
        const std::size_t n = xyz.size() / 3;
        if (!ids.empty() && ids.size() != n) fail(stepName, "ids do not match the particle count");
        std::string name;
        h5::Handle group = createStepGroup(stepNumber, time, name);
        const char* axes[3] = {"x", "y", "z"};
        for (int c = 0; c < 3; ++c)
            writeColumn(group.get(), axes[c], memType, fileType, xyz.data() + c, n, 3, name);
        if (!ids.empty())
            writeColumn(group.get(), "id", H5T_NATIVE_INT64, H5T_STD_I64LE, ids.data(), n, 1, name);
        for (const Field& f : fields) {
            const auto comps = static_cast<std::size_t>(f.components);
            if (f.components < 1 || f.values.size() != n * comps)
                fail(name + "/" + f.name, "field size does not match the particle count");
            for (std::size_t c = 0; c < comps; ++c)
                writeColumn(group.get(), comps == 1 ? f.name : f.name + "_" + std::to_string(c),
                            H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, f.values.data() + c, n, comps, name);
        }
    }
};

H5PartWriter::H5PartWriter(std::filesystem::path path) : mImpl(std::make_unique<Impl>()) {
    h5::quiet();
    static std::atomic<unsigned> counter{0};
    mImpl->path = std::move(path);
    mImpl->temp = mImpl->path;
    mImpl->temp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    mImpl->file =
        h5::Handle(H5Fcreate(mImpl->temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    if (!mImpl->file) mImpl->fail("", "cannot create " + mImpl->temp.string());
}

H5PartWriter::~H5PartWriter() {
    if (!mImpl->committed) {
        mImpl->endStep();
        mImpl->file.reset();
        std::error_code ec;
        std::filesystem::remove(mImpl->temp, ec);
    }
}

void H5PartWriter::setFileAttribute(const std::string& name, double value) {
    h5::Handle scalar(H5Screate(H5S_SCALAR));
    if (H5Aexists(mImpl->file.get(), name.c_str()) > 0) H5Adelete(mImpl->file.get(), name.c_str());
    h5::Handle attr(H5Acreate2(mImpl->file.get(), name.c_str(), H5T_IEEE_F64LE, scalar.get(),
                               H5P_DEFAULT, H5P_DEFAULT));
    if (!attr || H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value) < 0)
        mImpl->fail("/", "cannot write attribute " + name);
}

void H5PartWriter::setFileAttribute(const std::string& name, const std::string& value) {
    h5::Handle scalar(H5Screate(H5S_SCALAR));
    h5::Handle type(H5Tcopy(H5T_C_S1));
    H5Tset_size(type.get(), value.size() + 1);
    if (H5Aexists(mImpl->file.get(), name.c_str()) > 0) H5Adelete(mImpl->file.get(), name.c_str());
    h5::Handle attr(H5Acreate2(mImpl->file.get(), name.c_str(), type.get(), scalar.get(),
                               H5P_DEFAULT, H5P_DEFAULT));
    if (!attr || H5Awrite(attr.get(), type.get(), value.c_str()) < 0)
        mImpl->fail("/", "cannot write attribute " + name);
}

void H5PartWriter::writeStep(std::size_t stepNumber, double time, std::span<const float> xyz,
                             std::span<const std::int64_t> ids, std::span<const Field> fields) {
    mImpl->writeStep(stepNumber, time, xyz, ids, fields, H5T_NATIVE_FLOAT, H5T_IEEE_F32LE);
}

void H5PartWriter::writeStep(std::size_t stepNumber, double time, std::span<const double> xyz,
                             std::span<const std::int64_t> ids, std::span<const Field> fields) {
    mImpl->writeStep(stepNumber, time, xyz, ids, fields, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE);
}

void H5PartWriter::setChunkRows(std::size_t rows) {
    mImpl->chunkRows = rows;
}

void H5PartWriter::beginStep(std::size_t stepNumber, double time, std::size_t rows,
                             std::span<const Column> columns) {
    Impl& m = *mImpl;
    m.endStep();
    h5::Handle group = m.createStepGroup(stepNumber, time, m.openStep);
    for (const Column& c : columns)
        m.openColumns.push_back(m.createDataset(
            group.get(), c.name, c.int64 ? H5T_STD_I64LE : H5T_IEEE_F32LE, rows, m.openStep));
    m.openSpecs.assign(columns.begin(), columns.end());
    m.openGroup = std::move(group);
    m.openRows = rows;
}

void H5PartWriter::writeRows(std::size_t column, std::size_t first, std::span<const float> values) {
    mImpl->writeRows(column, first, values.data(), values.size(), false);
}

void H5PartWriter::writeRows(std::size_t column, std::size_t first,
                             std::span<const std::int64_t> values) {
    mImpl->writeRows(column, first, values.data(), values.size(), true);
}

void H5PartWriter::commit() {
    if (mImpl->committed) return;
    mImpl->endStep();
    if (H5Fflush(mImpl->file.get(), H5F_SCOPE_GLOBAL) < 0) mImpl->fail("", "flush failed");
    mImpl->file.reset();
    if (const int fd = ::open(mImpl->temp.c_str(), O_RDONLY); fd >= 0) {
        ::fsync(fd);
        ::close(fd);
    }
    std::error_code ec;
    std::filesystem::rename(mImpl->temp, mImpl->path, ec);
    if (ec) {
        std::filesystem::remove(mImpl->temp, ec);
        mImpl->fail("", "cannot rename the finished file into place");
    }
    mImpl->committed = true;
}

}  // namespace plume::ingest
