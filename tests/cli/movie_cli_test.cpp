// SPDX-License-Identifier: MIT
// plume render --movie: a range encoded by the ffmpeg program (tools/setup.sh installs it), the
// frames kept with -o DIR or not left behind without it, and a clear error when ffmpeg is absent.
#include <gtest/gtest.h>

#include <filesystem>

#include "CliRun.h"

using plume::test::runPlume;
using plume::test::scratch;

namespace {

const std::string& movieDemo() {
    static const std::string path = [] {
        const auto dir = scratch() / "movie-demo";
        const auto r =
            runPlume("demo karman --particles 3000 --steps 4 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

bool haveFfmpeg() {
    return std::system("command -v ffmpeg >/dev/null 2>&1") == 0;
}

/// Frames of a movie as ffprobe counts them; -1 when it cannot tell.
int frameCount(const std::filesystem::path& movie) {
    const auto out = scratch() / "ffprobe.txt";
    const std::string cmd =
        "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
        "stream=nb_read_frames,width,height "
        "-of csv=p=0 '" +
        movie.string() + "' >" + out.string() + " 2>&1";
    if (std::system(cmd.c_str()) != 0) return -1;
    const std::string text = plume::test::slurp(out);  // "width,height,frames"
    const auto last = text.rfind(',');
    return last == std::string::npos ? -1 : std::atoi(text.c_str() + last + 1);
}

}  // namespace

TEST(MovieCli, ARangeBecomesAMovieOfOneFramePerStep) {
    if (!haveFfmpeg()) GTEST_SKIP() << "ffmpeg is not installed (tools/setup.sh installs it)";
    const auto dir = scratch() / "movie-frames";
    const auto movie = scratch() / "movie" / "karman.mp4";
    std::filesystem::remove_all(movie.parent_path());
    auto r = runPlume("render " + movieDemo() + " --steps 0:3 --size 96x64 --shading none -o " +
                      dir.string() + " --movie " + movie.string() + " --movie-fps 12 --cache " +
                      (scratch() / "movie-cache").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    ASSERT_TRUE(std::filesystem::is_regular_file(movie)) << r.out;
    EXPECT_GT(std::filesystem::file_size(movie), 1000u);
    EXPECT_EQ(frameCount(movie), 4);
    EXPECT_EQ(plume::test::countFiles(dir, ".png"), 4u) << "-o DIR keeps the frames";
    // Nothing half-written beside it: no partial file, no frame list, no log.
    std::size_t entries = 0;
    for (const auto& e : std::filesystem::directory_iterator(movie.parent_path()))
        entries++, (void)e;
    EXPECT_EQ(entries, 1u);

    // Without -o the frames are temporary; without --steps every step is a frame.
    const auto movie2 = scratch() / "movie2" / "all.mkv";
    std::filesystem::remove_all(movie2.parent_path());
    r = runPlume("render " + movieDemo() + " --size 64x48 --shading none --movie " +
                 movie2.string() + " --cache " + (scratch() / "movie-cache").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(frameCount(movie2), 4);
    EXPECT_EQ(plume::test::countFiles(movie2.parent_path(), ".png"), 0u);
}

TEST(MovieCli,
     WithoutFfmpegItSaysSoAndWritesNoMovie) {  // --ffmpeg names a program that is not there
    const auto movie = scratch() / "movie3" / "none.mp4";
    std::filesystem::remove_all(movie.parent_path());
    const auto r2 = runPlume("render " + movieDemo() + " --steps 0:1 --size 64x48 --movie " +
                             movie.string() + " --cache " + (scratch() / "movie-cache").string() +
                             " --ffmpeg /nonexistent/ffmpeg");
    EXPECT_NE(r2.rc, 0);
    EXPECT_NE(r2.err.find("ffmpeg"), std::string::npos) << r2.err;
    EXPECT_FALSE(std::filesystem::exists(movie));
}

TEST(MovieCli, BadMovieArgumentsAreClearErrors) {
    auto r = runPlume("render " + movieDemo() + " --steps 0:1 --movie " +
                      (scratch() / "x.mp4").string() + " --movie-fps 0");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.err.find("--movie-fps"), std::string::npos) << r.err;
    r = runPlume("render " + movieDemo() + " --steps 0:1");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.err.find("-o"), std::string::npos) << r.err;
}
