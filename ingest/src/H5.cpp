// SPDX-License-Identifier: MIT
#include "H5.h"

#include "Util.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

namespace plume::ingest::h5 {

void quiet() noexcept {
    // The automatic error stack printer is per thread in thread-safe builds.
    thread_local bool done = false;
    if (!done) {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        done = true;
    }
}

Handle& Handle::operator=(Handle&& o) noexcept {
    if (this != &o) {
        reset();
        mId = o.mId;
        o.mId = H5I_INVALID_HID;
    }
    return *this;
}

void Handle::reset() noexcept {
    if (mId >= 0) H5Idec_ref(mId);
    mId = H5I_INVALID_HID;
}

namespace {

// String attributes are shown (plume info, the viewer) and put in JSON: escaped and capped.
constexpr std::size_t kMaxStringBytes = 4096;

// The most specific message on HDF5's error stack, e.g. "truncated file: eof = 1024, ...".
std::string lastMessage() {
    std::string deepest;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
            auto* out = static_cast<std::string*>(data);
            if (n == 0 && err->desc) *out = err->desc;
            return 0;
        },
        &deepest);
    H5Eclear2(H5E_DEFAULT);
    return deepest;
}

// Every failure names a cause: HDF5's innermost message, or that it gave none.
std::string withHdf5(const std::string& reason) {
    const std::string msg = lastMessage();
    return reason +
           (msg.empty() ? " (HDF5 gave no reason: damaged file?)" : " (HDF5: " + msg + ")");
}

// HDF5 converts numbers through the bit fields a type message declares, without checking
// them: a damaged message (a float whose exponent lies past its size) makes it read out of
// bounds. Only the standard integer and IEEE layouts (either byte order) are read.
bool standardNumber(hid_t type) {
    static const hid_t kStandard[] = {
        H5T_STD_I8LE,  H5T_STD_I8BE,   H5T_STD_U8LE,   H5T_STD_U8BE,   H5T_STD_I16LE,
        H5T_STD_I16BE, H5T_STD_U16LE,  H5T_STD_U16BE,  H5T_STD_I32LE,  H5T_STD_I32BE,
        H5T_STD_U32LE, H5T_STD_U32BE,  H5T_STD_I64LE,  H5T_STD_I64BE,  H5T_STD_U64LE,
        H5T_STD_U64BE, H5T_IEEE_F32LE, H5T_IEEE_F32BE, H5T_IEEE_F64LE, H5T_IEEE_F64BE};
    for (hid_t t : kStandard)
        if (H5Tequal(type, t) > 0) return true;
    // Time attributes may be long double (openPMD allows it); only the native layout.
    return H5Tequal(type, H5T_NATIVE_LDOUBLE) > 0;
}

const char* fileKind(std::filesystem::file_type type) {
    switch (type) {
        case std::filesystem::file_type::fifo:
            return "a FIFO (named pipe)";
        case std::filesystem::file_type::character:
            return "a character device";
        case std::filesystem::file_type::block:
            return "a block device";
        case std::filesystem::file_type::socket:
            return "a socket";
        default:
            return "not a regular file";
    }
}

}  // namespace

void Where::fail(const std::string& object, const std::string& reason) const {
    throw IngestError(file, object, step, reason);
}

bool hasHdf5Signature(const std::string& path) {
    // The superblock may follow a user block of 512 * 2^k bytes.
    static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;  // a FIFO would block
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::uint64_t>(in.tellg());
    for (std::uint64_t off = 0; off + 8 <= size; off = off == 0 ? 512 : off * 2) {
        unsigned char buf[8];
        in.seekg(static_cast<std::streamoff>(off));
        if (!in.read(reinterpret_cast<char*>(buf), 8)) return false;
        if (std::memcmp(buf, sig, 8) == 0) return true;
    }
    return false;
}

Handle openFile(const std::string& path) {
    quiet();
    const Where where{path, std::nullopt};
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
        where.fail("", "cannot access: " + ec.message());
    if (ec || !std::filesystem::exists(status)) where.fail("", "no such file");
    if (std::filesystem::is_directory(status)) where.fail("", "is a folder, not an HDF5 file");
    // A FIFO or a device would block the signature check (and HDF5) forever, or read a
    // stream that is not a file: refused before anything opens it.
    if (!std::filesystem::is_regular_file(status))
        where.fail("", std::string("is ") + fileKind(status.type()) +
                           ", not a regular file: refused (HDF5 files are regular files)");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) where.fail("", "cannot read its size: " + ec.message());
    if (size == 0) where.fail("", "empty file");
    if (!hasHdf5Signature(path))
        where.fail("", "not an HDF5 file (no HDF5 signature; unreadable or another format)");
    // Default access properties: a different close degree would make HDF5 refuse a second
    // open of the same file elsewhere in the process.
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    if (!file) where.fail("", withHdf5("cannot open as HDF5 (truncated or damaged?)"));
    return file;
}

namespace {

std::vector<std::string> splitPath(const std::string& path) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : path) {
        if (c == '/') {
            if (!cur.empty()) parts.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) parts.push_back(cur);
    return parts;
}

}  // namespace

Kind kindOf(hid_t loc, const std::string& name, const Where& where) {
    quiet();
    const bool absolute = !name.empty() && name.front() == '/';
    std::string prefix = absolute ? "/" : "";
    for (const std::string& part : splitPath(name)) {
        prefix += (prefix.empty() || prefix.back() == '/') ? part : "/" + part;
        const htri_t exists = H5Lexists(loc, prefix.c_str(), H5P_DEFAULT);
        if (exists < 0) where.fail(prefix, withHdf5("cannot look up link"));
        if (exists == 0) return Kind::Missing;
        H5L_info_t info;
        if (H5Lget_info(loc, prefix.c_str(), &info, H5P_DEFAULT) < 0)
            where.fail(prefix, withHdf5("cannot read link"));
        if (info.type == H5L_TYPE_EXTERNAL)
            where.fail(prefix,
                       "is an external link to another file; refused (copy the data "
                       "into this file, or open the other file directly)");
        if (info.type != H5L_TYPE_HARD && info.type != H5L_TYPE_SOFT)
            where.fail(prefix, "is a user-defined link; refused");
    }
    H5O_info_t oinfo;
    if (H5Oget_info_by_name2(loc, name.empty() ? "." : name.c_str(), &oinfo, H5O_INFO_BASIC,
                             H5P_DEFAULT) < 0) {
        H5Eclear2(H5E_DEFAULT);
        return Kind::Missing;  // a dangling soft link
    }
    switch (oinfo.type) {
        case H5O_TYPE_GROUP:
            return Kind::Group;
        case H5O_TYPE_DATASET:
            return Kind::Dataset;
        default:
            return Kind::Other;
    }
}

Handle openGroup(hid_t loc, const std::string& name, const Where& where) {
    switch (kindOf(loc, name, where)) {
        case Kind::Missing:
            where.fail(name, "no such group");
        case Kind::Dataset:
            where.fail(name, "is a dataset where a group was expected");
        case Kind::Other:
            where.fail(name, "is not a group");
        case Kind::Group:
            break;
    }
    Handle g(H5Gopen2(loc, name.c_str(), H5P_DEFAULT));
    if (!g) where.fail(name, withHdf5("cannot open group"));
    return g;
}

Handle openDataset(hid_t loc, const std::string& name, const Where& where) {
    switch (kindOf(loc, name, where)) {
        case Kind::Missing:
            where.fail(name, "no such dataset");
        case Kind::Group:
            where.fail(name, "is a group where a dataset was expected");
        case Kind::Other:
            where.fail(name, "is not a dataset");
        case Kind::Dataset:
            break;
    }
    Handle d(H5Dopen2(loc, name.c_str(), H5P_DEFAULT));
    if (!d) where.fail(name, withHdf5("cannot open dataset"));
    return d;
}

std::vector<std::string> linkNames(hid_t loc, const std::string& groupPath, const Where& where) {
    quiet();
    std::vector<std::string> names;
    hsize_t idx = 0;
    const herr_t rc = H5Literate(
        loc, H5_INDEX_NAME, H5_ITER_INC, &idx,
        [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
            static_cast<std::vector<std::string>*>(data)->emplace_back(name);
            return 0;
        },
        &names);
    if (rc < 0) where.fail(groupPath, withHdf5("cannot list group members"));
    return names;
}

std::size_t Shape::elements() const {
    std::size_t n = 1;
    for (hsize_t d : dims)
        if (__builtin_mul_overflow(n, static_cast<std::size_t>(d), &n))
            return static_cast<std::size_t>(-1);
    return n;
}

Shape shapeOf(hid_t dataset, const std::string& object, const Where& where) {
    Shape shape;
    Handle space(H5Dget_space(dataset));
    if (!space) where.fail(object, withHdf5("cannot read dataspace"));
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) where.fail(object, withHdf5("cannot read rank"));
    if (H5Sget_simple_extent_type(space.get()) == H5S_NULL) {
        shape.dims = {0};
    } else {
        shape.dims.resize(static_cast<std::size_t>(rank));
        if (rank > 0 && H5Sget_simple_extent_dims(space.get(), shape.dims.data(), nullptr) < 0)
            where.fail(object, withHdf5("cannot read dimensions"));
    }
    Handle type(H5Dget_type(dataset));
    if (!type) where.fail(object, withHdf5("cannot read type"));
    const H5T_class_t cls = H5Tget_class(type.get());
    const std::size_t size = H5Tget_size(type.get());
    if (cls == H5T_INTEGER) {
        const bool sign = H5Tget_sign(type.get()) == H5T_SGN_2;
        switch (size) {
            case 1:
                shape.type = sign ? ScalarType::Int8 : ScalarType::UInt8;
                break;
            case 2:
                shape.type = sign ? ScalarType::Int16 : ScalarType::UInt16;
                break;
            case 4:
                shape.type = sign ? ScalarType::Int32 : ScalarType::UInt32;
                break;
            case 8:
                shape.type = sign ? ScalarType::Int64 : ScalarType::UInt64;
                break;
            default:
                where.fail(object, "unsupported integer size " + std::to_string(size));
        }
    } else if (cls == H5T_FLOAT) {
        if (size != 4 && size != 8)
            where.fail(object, "unsupported float size " + std::to_string(size) + " bytes");
        shape.type = size == 4 ? ScalarType::Float32 : ScalarType::Float64;
    } else {
        const char* what = cls == H5T_STRING     ? "strings"
                           : cls == H5T_COMPOUND ? "a compound type"
                           : cls == H5T_ENUM     ? "an enum"
                           : cls == H5T_ARRAY    ? "an array type"
                           : cls == H5T_VLEN     ? "variable-length data"
                                                 : "a non-numeric type";
        where.fail(object, std::string("holds ") + what + ", expected numbers");
    }
    if (!standardNumber(type.get()))
        where.fail(object, "holds numbers in a non-standard bit layout (damaged file?)");
    Handle dcpl(H5Dget_create_plist(dataset));
    // A damaged layout message can declare less storage than the shape needs; HDF5 would
    // copy past it. (Unallocated storage, 0 bytes, reads as fill values and is fine.)
    const H5D_layout_t layout = dcpl ? H5Pget_layout(dcpl.get()) : H5D_LAYOUT_ERROR;
    if (layout == H5D_COMPACT || layout == H5D_CONTIGUOUS) {
        const hsize_t stored = H5Dget_storage_size(dataset);
        if (stored != 0 && double(stored) < double(shape.elements()) * double(size))
            where.fail(object, "stores fewer bytes than its shape declares (damaged file?)");
    }
    const int filters = dcpl ? H5Pget_nfilters(dcpl.get()) : 0;
    for (int i = 0; i < filters; ++i) {
        unsigned flags = 0;
        std::size_t nValues = 0;
        char name[80] = {};
        const H5Z_filter_t filter = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags,
                                                   &nValues, nullptr, sizeof name, name, nullptr);
        if (filter < 0) where.fail(object, withHdf5("cannot read its compression filters"));
        if (H5Zfilter_avail(filter) <= 0)
            where.fail(object, "is compressed with filter '" + std::string(name) + "' (id " +
                                   std::to_string(filter) +
                                   "), which this HDF5 library does not have");
    }
    return shape;
}

namespace {

void readAs(hid_t dataset, hid_t memType, const std::vector<hsize_t>& start,
            const std::vector<hsize_t>& count, void* out, const std::string& object,
            const Where& where, hsize_t rowStride = 1) {
    hsize_t total = 1;
    for (hsize_t c : count) total *= c;
    if (total == 0) return;
    Handle fileSpace(H5Dget_space(dataset));
    if (!fileSpace) where.fail(object, withHdf5("cannot read dataspace"));
    // The selection must have the dataset's own rank: HDF5 1.10 reads `rank` entries of
    // start and count whatever their length (a 1-D selection on a [N][1] dataset over-read
    // the heap). Callers address rows; trailing dimensions of extent 1 ([N][1], [N][3][1])
    // hold the same values in the same order, so they are selected whole.
    const int rank = H5Sget_simple_extent_ndims(fileSpace.get());
    if (rank < 0) where.fail(object, withHdf5("cannot read rank"));
    std::vector<hsize_t> first = start, rows = count;
    if (first.size() != rows.size())
        where.fail(object, "internal: selection start and count differ in rank");
    if (static_cast<std::size_t>(rank) != rows.size()) {
        std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
        if (rank > 0 && H5Sget_simple_extent_dims(fileSpace.get(), dims.data(), nullptr) < 0)
            where.fail(object, withHdf5("cannot read dimensions"));
        bool ones = rows.size() < dims.size();
        for (std::size_t d = rows.size(); ones && d < dims.size(); ++d) ones = dims[d] == 1;
        if (!ones) {
            std::string shape;
            for (hsize_t d : dims) shape += "[" + std::to_string(d) + "]";
            where.fail(object, "has shape " + (shape.empty() ? "[] (a scalar)" : shape) +
                                   " (rank " + std::to_string(rank) + "), where rank " +
                                   std::to_string(rows.size()) + " was expected");
        }
        first.resize(dims.size(), 0);
        rows.resize(dims.size(), 1);
    }
    std::vector<hsize_t> stride(rows.size(), 1);  // every rowStride-th row of the first axis
    if (!stride.empty()) stride[0] = rowStride;
    if (!rows.empty() && H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, first.data(),
                                             stride.data(), rows.data(), nullptr) < 0)
        where.fail(object, withHdf5("cannot select rows"));
    Handle memSpace(H5Screate_simple(1, &total, nullptr));
    if (H5Dread(dataset, memType, memSpace.get(), fileSpace.get(), H5P_DEFAULT, out) < 0)
        where.fail(object, withHdf5("read failed (damaged file?)"));
}

}  // namespace

void readDoubles(hid_t dataset, const std::vector<hsize_t>& start,
                 const std::vector<hsize_t>& count, double* out, const std::string& object,
                 const Where& where) {
    readAs(dataset, H5T_NATIVE_DOUBLE, start, count, out, object, where);
}

void readFloats(hid_t dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
                float* out, const std::string& object, const Where& where) {
    readAs(dataset, H5T_NATIVE_FLOAT, start, count, out, object, where);
}

void readFloatsStrided(hid_t dataset, hsize_t first, hsize_t count, hsize_t stride, float* out,
                       const std::string& object, const Where& where) {
    readAs(dataset, H5T_NATIVE_FLOAT, {first}, {count}, out, object, where, stride);
}

void readDoublesStrided(hid_t dataset, hsize_t first, hsize_t count, hsize_t stride, double* out,
                        const std::string& object, const Where& where) {
    readAs(dataset, H5T_NATIVE_DOUBLE, {first}, {count}, out, object, where, stride);
}

void readStored(hid_t dataset, ScalarType type, const std::vector<hsize_t>& start,
                const std::vector<hsize_t>& count, void* out, const std::string& object,
                const Where& where) {
    hid_t native = H5T_NATIVE_DOUBLE;
    switch (type) {
        case ScalarType::Int8:
            native = H5T_NATIVE_INT8;
            break;
        case ScalarType::UInt8:
            native = H5T_NATIVE_UINT8;
            break;
        case ScalarType::Int16:
            native = H5T_NATIVE_INT16;
            break;
        case ScalarType::UInt16:
            native = H5T_NATIVE_UINT16;
            break;
        case ScalarType::Int32:
            native = H5T_NATIVE_INT32;
            break;
        case ScalarType::UInt32:
            native = H5T_NATIVE_UINT32;
            break;
        case ScalarType::Int64:
            native = H5T_NATIVE_INT64;
            break;
        case ScalarType::UInt64:
            native = H5T_NATIVE_UINT64;
            break;
        case ScalarType::Float32:
            native = H5T_NATIVE_FLOAT;
            break;
        case ScalarType::Float64:
            native = H5T_NATIVE_DOUBLE;
            break;
    }
    readAs(dataset, native, start, count, out, object, where);
}

std::size_t sizeOf(ScalarType type) noexcept {
    static const std::size_t kSize[] = {1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
    return kSize[static_cast<int>(type)];
}

std::size_t readIds(hid_t dataset, const std::vector<hsize_t>& start,
                    const std::vector<hsize_t>& count, std::int64_t* out, const std::string& object,
                    const Where& where) {
    Handle type(H5Dget_type(dataset));
    if (!type) where.fail(object, withHdf5("cannot read type"));
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_FLOAT) {
        const bool u64 = cls == H5T_INTEGER && H5Tget_size(type.get()) == 8 &&
                         H5Tget_sign(type.get()) == H5T_SGN_NONE;
        readAs(dataset, u64 ? H5T_NATIVE_UINT64 : H5T_NATIVE_INT64, start, count, out, object,
               where);
        return 0;
    }
    // Float ids: read as double into the id buffer itself (same width) and convert here, so
    // that NaN has a defined result (INT64_MIN) and is counted instead of HDF5's choice.
    static_assert(sizeof(double) == sizeof(std::int64_t));
    readAs(dataset, H5T_NATIVE_DOUBLE, start, count, out, object, where);
    std::size_t n = 1, nonFinite = 0;
    for (hsize_t c : count) n *= static_cast<std::size_t>(c);
    constexpr double kLimit = 9.223372036854775e18;  // largest double below 2^63
    for (std::size_t i = 0; i < n; ++i) {
        double v;
        std::memcpy(&v, out + i, sizeof v);
        if (!std::isfinite(v)) ++nonFinite;
        out[i] = std::isnan(v)  ? std::numeric_limits<std::int64_t>::min()
                 : v >= kLimit  ? std::numeric_limits<std::int64_t>::max()
                 : v <= -kLimit ? std::numeric_limits<std::int64_t>::min()
                                : static_cast<std::int64_t>(v);
    }
    return nonFinite;
}

std::optional<std::int64_t> userFillValue(hid_t dataset, const std::string& object,
                                          const Where& where) {
    Handle dcpl(H5Dget_create_plist(dataset));
    H5D_fill_value_t status = H5D_FILL_VALUE_UNDEFINED;
    if (!dcpl || H5Pfill_value_defined(dcpl.get(), &status) < 0)
        where.fail(object, withHdf5("cannot read the fill value"));
    if (status != H5D_FILL_VALUE_USER_DEFINED) return std::nullopt;
    std::int64_t value = 0;
    if (H5Pget_fill_value(dcpl.get(), H5T_NATIVE_INT64, &value) < 0)
        where.fail(object, withHdf5("cannot read the fill value"));
    return value;
}

std::optional<double> numericAttribute(hid_t loc, const std::string& name,
                                       const std::string& object, const Where& where) {
    const auto values = numericArrayAttribute(loc, name, object, where);
    if (!values) return std::nullopt;
    return values->front();
}

std::optional<std::vector<double>> numericArrayAttribute(hid_t loc, const std::string& name,
                                                         const std::string& object,
                                                         const Where& where) {
    quiet();
    if (H5Aexists(loc, name.c_str()) <= 0) return std::nullopt;
    Handle attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
    if (!attr) where.fail(object, withHdf5("cannot open attribute " + name));
    Handle type(H5Aget_type(attr.get()));
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_INTEGER && cls != H5T_FLOAT)
        where.fail(object, "attribute " + name + " is not a number");
    if (!standardNumber(type.get()))
        where.fail(object, "attribute " + name + " has a non-standard number layout (damaged?)");
    Handle space(H5Aget_space(attr.get()));
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    if (n <= 0) where.fail(object, "attribute " + name + " is empty");
    if (n > (1 << 20)) where.fail(object, "attribute " + name + " is unexpectedly large");
    std::vector<double> values(static_cast<std::size_t>(n));
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, values.data()) < 0)
        where.fail(object, withHdf5("cannot read attribute " + name));
    return values;
}

namespace {

std::optional<std::string> readString(hid_t loc, const std::string& name, bool variable) {
    quiet();
    if (H5Aexists(loc, name.c_str()) <= 0) return std::nullopt;
    Handle attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
    if (!attr) return std::nullopt;
    Handle type(H5Aget_type(attr.get()));
    if (H5Tget_class(type.get()) != H5T_STRING) return std::nullopt;
    Handle space(H5Aget_space(attr.get()));
    if (H5Sget_simple_extent_npoints(space.get()) != 1) return std::nullopt;
    if (H5Tis_variable_str(type.get()) > 0) {
        if (!variable) return std::nullopt;
        Handle mem(H5Tcopy(H5T_C_S1));
        H5Tset_size(mem.get(), H5T_VARIABLE);
        H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // HDF5 converts no ASCII <-> UTF-8
        char* str = nullptr;
        if (H5Aread(attr.get(), mem.get(), &str) < 0 || !str) return std::nullopt;
        std::string out = util::shown(str, kMaxStringBytes);
        H5free_memory(str);
        return out;
    }
    const std::size_t size = H5Tget_size(type.get());
    if (size == 0 || size > (1 << 20)) return std::nullopt;
    std::string out(size + 1, '\0');  // room for the terminator of a NULLPAD string
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), size + 1);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    if (H5Aread(attr.get(), mem.get(), out.data()) < 0) return std::nullopt;
    out.resize(std::strlen(out.c_str()));
    return util::shown(out, kMaxStringBytes);
}

}  // namespace

std::optional<std::string> stringAttribute(hid_t loc, const std::string& name) {
    return readString(loc, name, true);
}

std::optional<std::string> fixedStringAttribute(hid_t loc, const std::string& name) {
    return readString(loc, name, false);
}

std::optional<std::vector<std::string>> stringArrayAttribute(hid_t loc, const std::string& name) {
    quiet();
    if (H5Aexists(loc, name.c_str()) <= 0) return std::nullopt;
    Handle attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
    if (!attr) return std::nullopt;
    Handle type(H5Aget_type(attr.get()));
    if (H5Tget_class(type.get()) != H5T_STRING) return std::nullopt;
    Handle space(H5Aget_space(attr.get()));
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    if (n <= 0 || n > 4096) return std::nullopt;
    const auto count = static_cast<std::size_t>(n);
    std::vector<std::string> out;
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    if (H5Tis_variable_str(type.get()) > 0) return std::nullopt;
    const std::size_t size = H5Tget_size(type.get());
    if (size == 0 || size > 4096) return std::nullopt;
    // One byte more per entry, so a NULLPAD string that fills its slot still terminates.
    std::vector<char> buf(count * (size + 1), '\0');
    H5Tset_size(mem.get(), size + 1);
    if (H5Aread(attr.get(), mem.get(), buf.data()) < 0) {
        H5Eclear2(H5E_DEFAULT);
        return std::nullopt;
    }
    for (std::size_t i = 0; i < count; ++i)
        out.push_back(util::shown(buf.data() + i * (size + 1), kMaxStringBytes));
    return out;
}

std::vector<std::string> attributeNames(hid_t loc) {
    quiet();
    std::vector<std::string> names;
    hsize_t idx = 0;
    H5Aiterate2(
        loc, H5_INDEX_NAME, H5_ITER_INC, &idx,
        [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
            static_cast<std::vector<std::string>*>(data)->emplace_back(name);
            return 0;
        },
        &names);
    H5Eclear2(H5E_DEFAULT);
    return names;
}

}  // namespace plume::ingest::h5
