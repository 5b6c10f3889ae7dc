// SPDX-License-Identifier: MIT
// Runs the plume binary as a user would and captures what it says.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "plume/render/Image.h"

namespace plume::test {

struct Result {
    int rc = -1;
    std::string out, err;
};

/// This test process's scratch folder, removed when the process ends (ctest runs each test in a
/// process of its own: 1511 of them had left 16 GB behind); PLUME_KEEP_TEST_SCRATCH=1 keeps it.
inline std::filesystem::path scratch() {
    struct Folder {
        std::filesystem::path path;
        Folder()
            : path(std::filesystem::temp_directory_path() /
                   ("plume-cli-test-" + std::to_string(::getpid()))) {
            std::filesystem::create_directories(path);
        }
        ~Folder() {
            const char* keep = std::getenv("PLUME_KEEP_TEST_SCRATCH");
            std::error_code ec;
            if (!(keep && *keep == '1') && ::getpid() == owner)
                std::filesystem::remove_all(path, ec);
        }
        pid_t owner = ::getpid();  // a forked child must not remove its parent's folder
    };
    static const Folder dir;
    return dir.path;
}

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline Result runPlume(const std::string& args) {
    const auto out = scratch() / "stdout", err = scratch() / "stderr";
    const std::string cmd =
        std::string(PLUME_BINARY) + " " + args + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

/// Share of a PNG's pixels that differ from its top-left pixel (the background) by more than 6
/// levels in red + green: how much of the picture shows something.
inline double coverage(const std::filesystem::path& png) {
    const render::Image img = render::readPng(png);
    std::size_t differ = 0;
    for (std::size_t p = 0; p < img.rgba.size(); p += 4)
        differ += std::abs(int(img.rgba[p]) - int(img.rgba[0])) +
                      std::abs(int(img.rgba[p + 1]) - int(img.rgba[1])) >
                  6;
    return double(differ) / double(img.rgba.size() / 4);
}

/// Files below `root` whose names end in `suffix` (0 when `root` does not exist).
inline std::size_t countFiles(const std::filesystem::path& root, const std::string& suffix) {
    std::size_t n = 0;
    if (std::filesystem::exists(root))
        for (const auto& e : std::filesystem::recursive_directory_iterator(root))
            n += e.path().string().ends_with(suffix);
    return n;
}

/// The first file below `root` whose name ends in `suffix`, if any.
inline std::optional<std::filesystem::path> firstFile(const std::filesystem::path& root,
                                                      const std::string& suffix) {
    if (std::filesystem::exists(root))
        for (const auto& e : std::filesystem::recursive_directory_iterator(root))
            if (e.path().string().ends_with(suffix)) return e.path();
    return std::nullopt;
}

inline std::string data(const std::string& rel) {
    return std::string(PLUME_TEST_DATA) + "/" + rel;
}

}  // namespace plume::test
