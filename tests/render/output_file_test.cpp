// SPDX-License-Identifier: MIT
// render::writeFileAtomically (issue 12): the bytes arrive whole or not at all, the reason is the
// OS's, no temporary is left behind, and a rename replaces the name, never another name's file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/render/Image.h"
#include "plume/render/OutputFile.h"

namespace fs = std::filesystem;
using plume::render::cannotCreateIn;
using plume::render::writeFileAtomically;

namespace {

std::string errorOf(const fs::path& path, const std::string& bytes) {
    try {
        writeFileAtomically(path, bytes, "the test file");
    } catch (const plume::Error& e) {
        return e.what();
    }
    return {};
}

std::size_t entries(const fs::path& dir) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n++, (void)e;
    return n;
}

}  // namespace

TEST(OutputFile, WritesTheBytesAndLeavesNoTemporary) {
    const plume::test::TempDir dir;
    const fs::path path = dir.path() / "out.bin";
    const std::string bytes(100000, 'x');
    writeFileAtomically(path, bytes, "the test file");
    const auto back = plume::test::fileBytes(path.string());
    EXPECT_EQ(std::string(back.begin(), back.end()), bytes);
    EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(OutputFile, ReplacesTheNameNotAHardLinkedFile) {
    const plume::test::TempDir dir;
    const fs::path path = dir.path() / "out.bin", other = dir.path() / "other.bin";
    std::ofstream(path) << "old";
    fs::create_hard_link(path, other);
    writeFileAtomically(path, "new", "the test file");
    const auto a = plume::test::fileBytes(path.string()),
               b = plume::test::fileBytes(other.string());
    EXPECT_EQ(std::string(a.begin(), a.end()), "new");
    EXPECT_EQ(std::string(b.begin(), b.end()), "old");
}

TEST(OutputFile, SaysWhyAndRemovesTheTemporary) {
    const plume::test::TempDir dir;
    EXPECT_EQ(errorOf(dir.path(), "x"),
              "cannot write the test file " + dir.path().string() + ": is a folder");
    const fs::path missing = dir.path() / "no" / "x.bin";
    EXPECT_EQ(errorOf(missing, "x"),
              "cannot write the test file " + missing.string() + ": No such file or directory");
    EXPECT_EQ(cannotCreateIn(dir.path() / "no"),
              std::optional<std::string>("No such file or directory"));
    EXPECT_EQ(cannotCreateIn(dir.path()), std::nullopt);
    EXPECT_EQ(entries(dir.path()), 0u) << "the probe is removed";
    // The PNG writer reports through it (it used to say "cannot write the PNG: Success").
    plume::render::Image img{2, 2, std::vector<std::uint8_t>(16, 255)};
    try {
        plume::render::writePng(img, dir.path());
        ADD_FAILURE() << "a PNG over a folder was accepted";
    } catch (const plume::Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "cannot write the PNG " + dir.path().string() + ": is a folder");
    }
    // A folder the OS refuses new files in even to root (sysfs), where there is one.
    if (cannotCreateIn("/sys")) {
        const std::string e = errorOf("/sys/plume-x.bin", "x");
        EXPECT_NE(e.find("cannot write the test file /sys/plume-x.bin: "), std::string::npos) << e;
        EXPECT_EQ(e.find("Success"), std::string::npos) << e;
    }
}
