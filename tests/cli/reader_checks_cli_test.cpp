// SPDX-License-Identifier: MIT
// What only the command shows of the readers' checks (issue 13): `info --json` on a string
// that is not UTF-8 prints JSON, `--follow` refuses repeated ids, `bake` on a file whose
// every step is unreadable says why, and `info` on a FIFO returns instead of blocking.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "CliRun.h"
#include "TestFiles.h"

using plume::test::H5Builder;
using plume::test::runPlume;

namespace {

std::string write(const std::string& name, bool latin1, bool repeatedIds, bool strings) {
    const std::string path = (plume::test::scratch() / name).string();
    H5Builder b(path);
    for (int s = 0; s < 2; ++s) {
        const std::string g = "/Step#" + std::to_string(s);
        if (strings) {
            b.group(g);
            b.strings(g + "/x", {"1", "2", "3"});
            b.doubles(g + "/y", {0, 1, 2}).doubles(g + "/z", {0, 1, 2});
            continue;
        }
        plume::test::addH5PartStep(b, g, {0, 0, 0, 1, 1, 1, 2, 2, 2}, double(s));
        b.int64s(g + "/id", repeatedIds && s == 1 ? std::vector<std::int64_t>{4, 5, 4}
                                                  : std::vector<std::int64_t>{4, 5, 6});
    }
    if (latin1) b.stringAttribute("/", "title", "r\xE9sultat \xFF");
    return path;
}

}  // namespace

TEST(ReaderChecksCli, InfoJsonWithAStringThatIsNotUtf8PrintsValidJson) {
    const std::string path = write("latin1.h5part", true, false, false);
    const auto r = runPlume("info --json " + path);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto doc = nlohmann::json::parse(r.out);  // throws on invalid JSON
    EXPECT_EQ(doc[0]["properties"]["title"], "r\\xE9sultat \\xFF");
}

TEST(ReaderChecksCli, FollowRefusesRepeatedIds) {
    const std::string path = write("repeated.h5part", false, true, false);
    const auto r = runPlume("info " + path + " --query 'id == 4' --steps 0:1 --follow");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(path + ": step 1: 1 of 3 particles repeat an id of that step, so "
                                "--follow cannot tell them apart"),
              std::string::npos)
        << r.err;
}

TEST(ReaderChecksCli, BakeOfAFileWithoutAReadableStepSaysWhy) {
    const std::string path = write("strings.h5part", false, false, true);
    const auto r =
        runPlume("bake " + path + " --cache " + (plume::test::scratch() / "cache").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(path + ": no step can be read (2 steps): step 0 (/Step#0): /Step#0/x: "
                                "holds strings, expected numbers (and 1 more step like it)"),
              std::string::npos)
        << r.err;
}

TEST(ReaderChecksCli, InfoOnAFifoIsRefusedInsteadOfBlocking) {
    const std::string fifo = (plume::test::scratch() / "pipe.h5part").string();
    ::unlink(fifo.c_str());
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const auto r = runPlume("info " + fifo);  // blocked forever before
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find(fifo + ": is a FIFO (named pipe), not a regular file"), std::string::npos)
        << r.err;
    ::unlink(fifo.c_str());
}
