// SPDX-License-Identifier: MIT
// What the readers check on input that used to crash, block or read wrong data without a
// word (issue 13): strings that are not UTF-8, ids as stored (uint64, NaN, repeated), NaN
// times, H5MD box edges, openPMD unitSI and time, files with several layouts' markers,
// [N][1] datasets, FIFOs and steps that all fail. Each case is a file written here.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "H5.h"
#include "TestFiles.h"
#include "Util.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::TempDir;

namespace {

std::string joined(const std::vector<std::string>& lines) {
    std::string all;
    for (const std::string& l : lines) all += l + "\n";
    return all;
}

// Fails the test unless exactly one line of `lines` holds every part.
void expectLine(const std::vector<std::string>& lines, const std::vector<std::string>& parts) {
    std::size_t hits = 0;
    for (const std::string& l : lines) {
        bool all = true;
        for (const std::string& p : parts) all = all && l.find(p) != std::string::npos;
        hits += all;
    }
    EXPECT_EQ(hits, 1u) << "no single line has all of the parts; lines:\n" << joined(lines);
}

std::string openError(const std::string& path, OpenOptions options = {}) {
    try {
        (void)Dataset::open(path, options);
    } catch (const IngestError& e) {
        return e.what();
    }
    return "";
}

// x = 0..n-1, y = 1, z = 2 at one step.
void step(H5Builder& b, const std::string& group, std::size_t n, double time) {
    std::vector<double> xyz;
    for (std::size_t i = 0; i < n; ++i) xyz.insert(xyz.end(), {double(i), 1.0, 2.0});
    plume::test::addH5PartStep(b, group, xyz, time);
}

// The root attributes of a groupBased openPMD 1.1 file and its iteration group /data/0.
void openPmdRoot(H5Builder& b) {
    b.stringAttribute("/", "openPMD", "1.1.0");
    b.stringAttribute("/", "basePath", "/data/%T/");
    b.stringAttribute("/", "iterationEncoding", "groupBased");
    b.stringAttribute("/", "iterationFormat", "/data/%T/");
    b.stringAttribute("/", "particlesPath", "particles/");
    b.group("/data/0");
}

}  // namespace

// --- strings from files ---------------------------------------------------------------

TEST(ReaderChecks, ShownTextEscapesControlsAndBytesThatAreNotUtf8AndIsCapped) {
    using util::shown;
    EXPECT_EQ(shown("plain ascii"), "plain ascii");
    EXPECT_EQ(shown("unit \xC2\xB7 m"), "unit \xC2\xB7 m");  // valid UTF-8 is kept
    EXPECT_EQ(shown("bad \xFF\xFE end"), "bad \\xFF\\xFE end");
    EXPECT_EQ(shown("cut \xE2\x82"), "cut \\xE2\\x82");   // a truncated sequence
    EXPECT_EQ(shown("\xC0\xAF"), "\\xC0\\xAF");           // overlong '/'
    EXPECT_EQ(shown("\xED\xA0\x80"), "\\xED\\xA0\\x80");  // a surrogate
    EXPECT_EQ(shown("tab\tnew\nline\x1B[31m"), "tab\\x09new\\x0Aline\\x1B[31m");
    EXPECT_EQ(shown(std::string(5000, 'a'), 100), std::string(100, 'a') + "...");
}

TEST(ReaderChecks, StringAttributesThatAreNotUtf8AreEscapedAndMessagesCapped) {
    TempDir dir;
    const std::string path = dir.file("latin1.h5part");
    const std::string longName(3000, 'q');
    {
        H5Builder b(path);
        step(b, "/Step#0", 3, 0.0);
        b.stringAttribute("/", "creator", "caf\xE9 \xFF\x01");  // Latin-1 bytes, a control
        b.strings("/Step#0/" + longName, {"a", "b", "c"});      // skipped, with a warning
    }
    const Dataset ds = Dataset::open(path);
    std::string creator;
    for (const auto& [k, v] : ds.properties())
        if (k == "creator") creator = v;
    EXPECT_EQ(creator, "caf\\xE9 \\xFF\\x01");
    const std::vector<std::string> warnings = ds.warnings();
    expectLine(warnings, {path, "holds strings, expected numbers", "skipped"});
    for (const std::string& w : warnings)
        EXPECT_LE(w.size(), util::kMaxMessageBytes + 3) << "a message built from a 3000-byte name";
}

// --- ids as stored ---------------------------------------------------------------------

TEST(ReaderChecks, Uint64IdsAbove2To63KeepTheirBitsInH5PartAndThePlainLayout) {
    TempDir dir;
    // Exactly representable in double: 2^63, 2^63 + 4096, 2^64 - 4096, and a small one.
    const std::vector<double> big = {9223372036854775808.0, 9223372036854779904.0,
                                     18446744073709547520.0, 7.0};
    const std::vector<std::uint64_t> bits = {9223372036854775808ull, 9223372036854779904ull,
                                             18446744073709547520ull, 7ull};
    std::vector<std::int64_t> expected;
    for (std::uint64_t u : bits) expected.push_back(static_cast<std::int64_t>(u));
    const std::string h5part = dir.file("big.h5part");
    {
        H5Builder b(h5part);
        step(b, "/Step#0", 4, 0.0);
        b.numbers("/Step#0/id", big, {}, H5T_STD_U64LE);
    }
    const ParticleStep a = Dataset::open(h5part).readStep(0);
    EXPECT_EQ(a.ids, expected);
    EXPECT_EQ(a.duplicateIds, 0u);
    EXPECT_TRUE(a.warnings.empty()) << joined(a.warnings);

    const std::string plain = dir.file("big.h5");
    {
        H5Builder b(plain);
        std::vector<double> xyz;
        for (int i = 0; i < 4; ++i) xyz.insert(xyz.end(), {double(i), 0.0, 0.0});
        b.doubles("/pos", xyz, {4, 3});
        b.numbers("/ids", big, {}, H5T_STD_U64LE);
    }
    OpenOptions options;
    options.plain = PlainLayout{"/pos", "/ids", "", {}};
    EXPECT_EQ(Dataset::open(plain, options).readStep(0).ids, expected);
}

TEST(ReaderChecks, NanAndRepeatedIdsAreWarnedWithCounts) {
    TempDir dir;
    const std::string path = dir.file("floatids.h5part");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    {
        H5Builder b(path);
        step(b, "/Step#0", 6, 0.0);
        b.numbers("/Step#0/id", {0, nan, 2, nan, 4, 5}, {}, H5T_IEEE_F64LE);
        step(b, "/Step#1", 6, 1.0);
        b.numbers("/Step#1/id", {10, 11, 10, 12, 11, 10}, {}, H5T_STD_I64LE);
        step(b, "/Step#2", 4, 2.0);  // ids in a range wider than 8x the count: the sorted check
        b.numbers("/Step#2/id", {1e12, 5, 1e12, -3e15}, {}, H5T_STD_I64LE);
    }
    const Dataset ds = Dataset::open(path);
    const ParticleStep s0 = ds.readStep(0);
    EXPECT_EQ(s0.nonFiniteIds, 2u);
    EXPECT_EQ(s0.ids[1], std::numeric_limits<std::int64_t>::min());
    EXPECT_EQ(s0.ids[2], 2);
    EXPECT_EQ(s0.duplicateIds, 1u);  // the two NaN ids cannot be told apart either
    expectLine(s0.warnings, {path, "(step 0)", "2 of 6 particle ids are NaN or infinite"});
    expectLine(s0.warnings, {path, "(step 0)", "1 of 6 particles repeat an id"});

    const ParticleStep s1 = ds.readStep(1);
    EXPECT_EQ(s1.nonFiniteIds, 0u);
    EXPECT_EQ(s1.duplicateIds, 3u);  // 10 three times, 11 twice
    expectLine(s1.warnings, {"/Step#1 (step 1): 3 of 6 particles repeat an id of this step"});
    EXPECT_EQ(ds.readStep(2).duplicateIds, 1u);

    ReadRequest noIds;
    noIds.ids = false;  // the check costs nothing when ids are not read
    EXPECT_EQ(ds.readStep(1, noIds).duplicateIds, 0u);
}

// --- warnings for data that would be silently wrong --------------------------------------

TEST(ReaderChecks, NanStepTimesAreWarned) {
    TempDir dir;
    const std::string path = dir.file("nantime.h5part");
    {
        H5Builder b(path);
        step(b, "/Step#0", 2, 0.0);
        step(b, "/Step#1", 2, std::nan(""));
        step(b, "/Step#2", 2, std::nan(""));
    }
    const Dataset ds = Dataset::open(path);
    expectLine(ds.warnings(), {"2 of 3 steps have a NaN or infinite time", "step 1, /Step#1"});
}

TEST(ReaderChecks, H5mdBoxEdgesThatAreZeroOrNegativeAreNotUsedToUnwrap) {
    TempDir dir;
    const std::string path = dir.file("box.h5");
    {
        H5Builder b(path);
        b.group("/h5md");
        b.attributeArray("/h5md", "version", {1, 1}, H5T_STD_I32LE);
        b.numbers("/particles/p/position/value", {0.5, 0.5, 0.5, 0.25, 0.5, 0.5}, {1, 2, 3},
                  H5T_IEEE_F64LE);
        b.numbers("/particles/p/position/step", {0}, {}, H5T_STD_I64LE);
        b.numbers("/particles/p/position/time", {0}, {}, H5T_IEEE_F64LE);
        b.numbers("/particles/p/image/value", {1, 0, 0, -1, 0, 0}, {1, 2, 3}, H5T_STD_I32LE);
        b.hardLink("/particles/p/image/step", "/particles/p/position/step");
        b.group("/particles/p/box");
        b.attribute("/particles/p/box", "dimension", 3);
        b.numbers("/particles/p/box/edges", {2.0, 0.0, -1.0}, {}, H5T_IEEE_F64LE);
    }
    const Dataset ds = Dataset::open(path);
    expectLine(ds.warnings(),
               {"/particles/p/box/edges", "frame 0: edge 1 is 0 (edges must be positive)",
                "1 of 1 steps are left wrapped"});
    const ParticleStep s = ds.readStep(0);
    EXPECT_DOUBLE_EQ(s.position(0).x, 0.5);  // not 0.5 + 1 * 2
    EXPECT_DOUBLE_EQ(s.position(1).x, 0.25);
}

TEST(ReaderChecks, OpenPmdUnitSiZeroOrNanAndAStringTimeAreNamed) {
    TempDir dir;
    const std::string path = dir.file("units.h5");
    {
        H5Builder b(path);
        openPmdRoot(b);
        b.stringAttribute("/data/0", "time", "0.5");  // a string where a number belongs
        const std::string s = "/data/0/particles/e";
        const char* axes[] = {"x", "y", "z"};
        const double units[] = {1.0, 0.0, std::nan("")};
        for (int a = 0; a < 3; ++a) {
            const std::string c = s + "/position/" + axes[a];
            b.numbers(c, {1, 2, 3}, {}, H5T_IEEE_F64LE);
            b.attribute(c, "unitSI", units[a]);
        }
    }
    const Dataset ds = Dataset::open(path);  // "no particle species" before
    ASSERT_EQ(ds.stepCount(), 1u);
    EXPECT_FALSE(ds.step(0).problem) << *ds.step(0).problem;
    EXPECT_EQ(ds.step(0).count, 3u);
    const std::vector<std::string> w = ds.warnings();
    expectLine(w, {path, "/data/0", "attribute time is not a number", "the step index stands in"});
    expectLine(w, {"/data/0/particles/e/position/y has unitSI 0", "every value times it is 0"});
    expectLine(w, {"/data/0/particles/e/position/z has unitSI nan", "NaN"});
}

TEST(ReaderChecks, OpenPmdWithNoReadableIterationSaysWhy) {
    TempDir dir;
    const std::string path = dir.file("broken.h5");
    {
        H5Builder b(path);
        openPmdRoot(b);
        b.externalLink("/data/0/particles", "elsewhere.h5", "/particles");
    }
    const std::string msg = openError(path);
    EXPECT_NE(msg.find(path + ": no particle species found: 1 of 1 iterations cannot be read"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("external link"), std::string::npos) << msg;
}

TEST(ReaderChecks, AFileWithSeveralLayoutsMarkersSaysWhichWasChosen) {
    TempDir dir;
    const std::string path = dir.file("both.h5");
    {
        H5Builder b(path);
        step(b, "/Step#0", 2, 0.0);
        b.stringAttribute("/", "openPMD", "1.1.0");
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(ds.layout(), "H5Part");
    expectLine(ds.warnings(),
               {path, "carries the markers of several layouts: read as H5Part (/Step#<n> groups)",
                "first in probing order (H5Part, openPMD, H5MD, PartType)",
                "also found: openPMD (root attribute openPMD)"});
}

// --- selections of the dataset's own rank ------------------------------------------------

TEST(ReaderChecks, ColumnDatasetsOfShapeNx1AreReadAsTheirValues) {
    TempDir dir;
    const std::string path = dir.file("columns.h5part");
    {
        H5Builder b(path);
        b.group("/Step#0");
        b.doubles("/Step#0/x", {1, 2, 3}, {3, 1});
        b.floats("/Step#0/y", {4, 5, 6}, {3, 1});
        b.doubles("/Step#0/z", {7, 8, 9});
        b.floats("/Step#0/mass", {0.5f, 0.25f, 0.125f}, {3, 1});
    }
    const Dataset ds = Dataset::open(path);
    const ParticleStep s = ds.readStep(0, {.allAttributes = true});
    ASSERT_EQ(s.count(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_DOUBLE_EQ(s.position(i).x, double(i + 1));
        EXPECT_DOUBLE_EQ(s.position(i).y, double(i + 4));
        EXPECT_DOUBLE_EQ(s.position(i).z, double(i + 7));
    }
    ASSERT_NE(s.attribute("mass"), nullptr);
    EXPECT_EQ(s.attribute("mass")->values, (std::vector<float>{0.5f, 0.25f, 0.125f}));
}

TEST(ReaderChecks, ASelectionOfAnotherRankIsRefusedNamingTheShape) {
    TempDir dir;
    const std::string path = dir.file("wide.h5");
    {
        H5Builder b(path);
        b.doubles("/wide", {1, 2, 3, 4, 5, 6, 7, 8}, {4, 2});
    }
    const h5::Handle file = h5::openFile(path);
    const h5::Where where{path, 3};
    const h5::Handle ds = h5::openDataset(file.get(), "/wide", where);
    std::vector<double> out(8);
    try {
        h5::readDoubles(ds.get(), {0}, {4}, out.data(), "/wide", where);
        FAIL() << "a 1-D selection on a [4][2] dataset was read";
    } catch (const IngestError& e) {
        EXPECT_EQ(std::string(e.what()), path +
                                             ": /wide (step 3): has shape [4][2] (rank 2), "
                                             "where rank 1 was expected");
    }
    h5::readDoubles(ds.get(), {1, 0}, {2, 2}, out.data(), "/wide", where);
    EXPECT_EQ(out[0], 3.0);
    EXPECT_EQ(out[3], 6.0);
}

// --- files that are not files, steps that all fail ----------------------------------------

TEST(ReaderChecks, FifosAreRefusedBeforeAnythingOpensThem) {
    TempDir dir;
    const std::string fifo = dir.file("pipe.h5part");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_EQ(openError(fifo),
              fifo +
                  ": is a FIFO (named pipe), not a regular file: refused (HDF5 files are "
                  "regular files)");
    EXPECT_EQ(openError("/dev/null"),
              "/dev/null: is a character device, not a regular file: refused (HDF5 files are "
              "regular files)");
    // In a folder, a FIFO is no candidate: the folder's own message, without blocking.
    EXPECT_NE(openError(dir.path().string()).find("0 of them HDF5"), std::string::npos);
}

TEST(ReaderChecks, WhenNoStepCanBeReadTheMergedReasonsAreGiven) {
    TempDir dir;
    const std::string path = dir.file("strings.h5part");
    {
        H5Builder b(path);
        for (int s = 0; s < 3; ++s) {
            const std::string g = "/Step#" + std::to_string(s);
            b.group(g);
            b.strings(g + "/x", {"1", "2"});
            b.doubles(g + "/y", {1, 2});
            b.doubles(g + "/z", {1, 2});
        }
        b.group("/Step#3");  // and one of another kind
        b.doubles("/Step#3/x", {1, 2}).doubles("/Step#3/y", {1}).doubles("/Step#3/z", {1, 2});
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(mergedStepProblems(ds),
              (std::vector<std::string>{
                  "step 0 (/Step#0): /Step#0/x: holds strings, expected numbers (and 2 more steps "
                  "like it)",
                  "step 3 (/Step#3): mismatched lengths: x has 2 rows, y has 1"}));
    try {
        requireReadableStep(ds);
        FAIL() << "no readable step, no error";
    } catch (const IngestError& e) {
        EXPECT_EQ(std::string(e.what()),
                  path +
                      ": no step can be read (4 steps): step 0 (/Step#0): /Step#0/x: holds "
                      "strings, expected numbers (and 2 more steps like it); step 3 (/Step#3): "
                      "mismatched lengths: x has 2 rows, y has 1");
    }
}

TEST(ReaderChecks, TheNoReadableStepMessageListsAFewKindsOfProblemAndCountsTheRest) {
    TempDir dir;
    const std::string path = dir.file("kinds.h5part");
    {
        H5Builder b(path);
        b.group("/Step#0");  // no coordinates
        b.group("/Step#1").strings("/Step#1/x", {"1"}).doubles("/Step#1/y", {1});
        b.doubles("/Step#1/z", {1});
        b.group("/Step#2").doubles("/Step#2/x", {1, 2}).doubles("/Step#2/y", {1});
        b.doubles("/Step#2/z", {1, 2});
        b.group("/Step#3").group("/Step#3/x").doubles("/Step#3/y", {1}).doubles("/Step#3/z", {1});
        b.group("/Step#4").doubles("/Step#4/x", {1, 2}, {1, 1, 2}).doubles("/Step#4/y", {1});
        b.doubles("/Step#4/z", {1});
        b.group("/Step#5").externalLink("/Step#5/x", "other.h5", "/x");
        b.doubles("/Step#5/y", {1}).doubles("/Step#5/z", {1});
    }
    const Dataset ds = Dataset::open(path);
    EXPECT_EQ(mergedStepProblems(ds).size(), 6u);
    try {
        requireReadableStep(ds);
        FAIL() << "no readable step, no error";
    } catch (const IngestError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("step 3 (/Step#3)"), std::string::npos) << msg;
        EXPECT_EQ(msg.find("step 4 (/Step#4)"), std::string::npos) << msg;
        EXPECT_NE(msg.find("; and 2 other kinds of problem (plume info lists every step)"),
                  std::string::npos)
            << msg;
    }
}
