/* SPDX-License-Identifier: MIT
 * h5cut frames FILE K: keeps the first K frames of an H5Part or H5MD file, in place.
 * h5cut rows FILE N: keeps the first N particles of every step of an H5Part file, in place.
 * Everything else stays as the writer made it (groups, attributes, types, chunking, filters).
 * Run on a copy, then h5repack the copy to drop the freed space (make-cuts.sh does both).
 *
 * H5Part: deletes the groups Step#n with n >= K and sets the root attribute NumSteps to K.
 * H5MD: every time-dependent element (a group holding `value`) keeps frames 0..K-1 of `value`,
 * `step` and `time`: a chunked dataset is shrunk with H5Dset_extent (its object header,
 * attributes and filters stay); a contiguous one (the small step/time arrays) is read, removed
 * and written again with its own type and creation properties. A dataset so recreated must have
 * no attributes (none in the files this was made for); the program stops if one has.
 * Rows: every dataset of every Step#n group keeps rows 0..N-1, the same way.
 *
 * Build: h5cc -O2 -o h5cut h5cut.c (HDF5 C API only; no Python). */
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static hsize_t keep;

static void die(const char* what, const char* name) {
    fprintf(stderr, "h5cut: %s: %s\n", what, name);
    exit(1);
}

/* Keeps rows 0..keep-1 (along the first dimension) of dataset `name` in group `g`. */
static void cutDataset(hid_t g, const char* name, const char* path) {
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0) die("cannot open dataset", path);
    hid_t space = H5Dget_space(d);
    int rank = H5Sget_simple_extent_ndims(space);
    hsize_t dims[H5S_MAX_RANK], maxdims[H5S_MAX_RANK];
    if (rank < 1) { /* a scalar step/time (fixed mode): nothing to cut */
        H5Sclose(space), H5Dclose(d);
        return;
    }
    H5Sget_simple_extent_dims(space, dims, maxdims);
    if (dims[0] <= keep) {
        H5Sclose(space), H5Dclose(d);
        return;
    }
    hid_t dcpl = H5Dget_create_plist(d);
    hsize_t newDims[H5S_MAX_RANK];
    memcpy(newDims, dims, sizeof dims);
    newDims[0] = keep;
    if (H5Pget_layout(dcpl) == H5D_CHUNKED) {
        if (H5Dset_extent(d, newDims) < 0) die("H5Dset_extent failed", path);
        printf("  %s: %llu -> %llu rows (shrunk in place)\n", path, (unsigned long long)dims[0],
               (unsigned long long)keep);
        H5Pclose(dcpl), H5Sclose(space), H5Dclose(d);
        return;
    }
    H5O_info_t info;
    if (H5Oget_info2(d, &info, H5O_INFO_NUM_ATTRS) < 0) die("H5Oget_info failed", path);
    if (info.num_attrs) die("a contiguous dataset with attributes (not handled)", path);
    hid_t type = H5Dget_type(d);
    size_t row = H5Tget_size(type);
    for (int i = 1; i < rank; ++i) row *= (size_t)dims[i];
    unsigned char* buf = malloc(row * (size_t)keep);
    if (!buf) die("out of memory", path);
    hsize_t start[H5S_MAX_RANK] = {0};
    if (H5Sselect_hyperslab(space, H5S_SELECT_SET, start, NULL, newDims, NULL) < 0)
        die("hyperslab failed", path);
    hid_t mem = H5Screate_simple(rank, newDims, NULL);
    if (H5Dread(d, type, mem, space, H5P_DEFAULT, buf) < 0) die("read failed", path);
    H5Dclose(d);
    if (H5Ldelete(g, name, H5P_DEFAULT) < 0) die("H5Ldelete failed", path);
    hsize_t newMax[H5S_MAX_RANK];
    memcpy(newMax, maxdims, sizeof maxdims);
    if (maxdims[0] != H5S_UNLIMITED) newMax[0] = keep;
    hid_t newSpace = H5Screate_simple(rank, newDims, newMax);
    d = H5Dcreate2(g, name, type, newSpace, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (d < 0 || H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) die("rewrite failed", path);
    printf("  %s: %llu -> %llu rows (rewritten)\n", path, (unsigned long long)dims[0],
           (unsigned long long)keep);
    free(buf);
    H5Sclose(newSpace), H5Sclose(mem), H5Tclose(type), H5Pclose(dcpl), H5Sclose(space), H5Dclose(d);
}

/* H5Ovisit callback: collects the groups holding a `value` dataset (time-dependent H5MD
 * elements); they are cut after the visit, which must not see the file change under it. */
struct Groups {
    char** names;
    size_t count, capacity;
};

static herr_t findElements(hid_t root, const char* name, const H5O_info_t* info, void* data) {
    struct Groups* groups = data;
    if (info->type != H5O_TYPE_GROUP || H5Lexists(root, name, H5P_DEFAULT) <= 0) return 0;
    hid_t g = H5Gopen2(root, name, H5P_DEFAULT);
    if (H5Lexists(g, "value", H5P_DEFAULT) > 0) {
        if (groups->count == groups->capacity) {
            groups->capacity = groups->capacity ? 2 * groups->capacity : 16;
            groups->names = realloc(groups->names, groups->capacity * sizeof *groups->names);
            if (!groups->names) die("out of memory", name);
        }
        groups->names[groups->count++] = strdup(name);
    }
    H5Gclose(g);
    return 0;
}

static void cutH5md(hid_t f) {
    struct Groups groups = {NULL, 0, 0};
    H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_INC, findElements, &groups, H5O_INFO_BASIC);
    for (size_t e = 0; e < groups.count; ++e) {
        hid_t g = H5Gopen2(f, groups.names[e], H5P_DEFAULT);
        const char* parts[] = {"value", "step", "time"};
        for (int i = 0; i < 3; ++i) {
            if (H5Lexists(g, parts[i], H5P_DEFAULT) <= 0) continue;
            H5O_info_t o;
            H5Oget_info_by_name2(g, parts[i], &o, H5O_INFO_BASIC, H5P_DEFAULT);
            if (o.type != H5O_TYPE_DATASET) continue;
            char path[1024];
            snprintf(path, sizeof path, "/%s/%s", groups.names[e], parts[i]);
            cutDataset(g, parts[i], path);
        }
        H5Gclose(g);
        free(groups.names[e]);
    }
    free(groups.names);
}

static void cutH5part(hid_t f) {
    H5G_info_t info;
    H5Gget_info(f, &info);
    /* Collect first, delete after: deleting while iterating by index skips links. */
    char** doomed = calloc(info.nlinks, sizeof *doomed);
    size_t n = 0;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        char name[256];
        H5Lget_name_by_idx(f, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
        char* end = NULL;
        if (strncmp(name, "Step#", 5) != 0) continue;
        const unsigned long long step = strtoull(name + 5, &end, 10);
        if (end == name + 5 || *end) continue;
        if (step >= keep) doomed[n++] = strdup(name);
    }
    for (size_t i = 0; i < n; ++i) {
        if (H5Ldelete(f, doomed[i], H5P_DEFAULT) < 0) die("H5Ldelete failed", doomed[i]);
        free(doomed[i]);
    }
    free(doomed);
    printf("  removed %zu Step# groups, kept Step#0..Step#%llu\n", n, (unsigned long long)keep - 1);
    if (H5Aexists(f, "NumSteps") > 0) {
        hid_t a = H5Aopen(f, "NumSteps", H5P_DEFAULT);
        const long long k = (long long)keep;
        if (H5Awrite(a, H5T_NATIVE_LLONG, &k) < 0) die("cannot write", "NumSteps");
        H5Aclose(a);
        printf("  NumSteps = %lld\n", k);
    }
}

/* Every dataset of every Step#n group keeps its first `keep` rows (particles). */
static void cutH5partRows(hid_t f) {
    H5G_info_t info;
    H5Gget_info(f, &info);
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        char name[256];
        H5Lget_name_by_idx(f, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
        if (strncmp(name, "Step#", 5) != 0) continue;
        hid_t g = H5Gopen2(f, name, H5P_DEFAULT);
        H5G_info_t step;
        H5Gget_info(g, &step);
        /* Names first: rewriting a dataset must not disturb the iteration. */
        char(*names)[256] = calloc(step.nlinks, sizeof *names);
        for (hsize_t k = 0; k < step.nlinks; ++k)
            H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, names[k], sizeof names[k], H5P_DEFAULT);
        for (hsize_t k = 0; k < step.nlinks; ++k) {
            H5O_info_t o;
            H5Oget_info_by_name2(g, names[k], &o, H5O_INFO_BASIC, H5P_DEFAULT);
            if (o.type != H5O_TYPE_DATASET) continue;
            char path[600];
            snprintf(path, sizeof path, "/%s/%s", name, names[k]);
            cutDataset(g, names[k], path);
        }
        free(names);
        H5Gclose(g);
    }
}

int main(int argc, char** argv) {
    const int rows = argc == 4 && strcmp(argv[1], "rows") == 0;
    if (argc != 4 || (!rows && strcmp(argv[1], "frames") != 0) || atoll(argv[3]) < 1) {
        fprintf(stderr, "usage: h5cut frames FILE K | h5cut rows FILE N  (in place)\n");
        return 2;
    }
    keep = (hsize_t)atoll(argv[3]);
    const char* file = argv[2];
    hid_t f = H5Fopen(file, H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0) die("not an HDF5 file I can write", file);
    const int h5md = H5Lexists(f, "h5md", H5P_DEFAULT) > 0;
    const int h5part = !h5md && H5Lexists(f, "Step#0", H5P_DEFAULT) > 0;
    if (!h5md && !h5part) die("neither H5MD (/h5md) nor H5Part (/Step#0)", file);
    printf("%s: %s, %s %llu\n", file, h5md ? "H5MD" : "H5Part", rows ? "rows" : "frames",
           (unsigned long long)keep);
    if (rows && !h5part) die("rows: only H5Part files", file);
    if (rows)
        cutH5partRows(f);
    else if (h5md)
        cutH5md(f);
    else
        cutH5part(f);
    if (H5Fclose(f) < 0) die("close failed", file);
    return 0;
}
