// SPDX-License-Identifier: MIT
#include "Movie.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "plume/Error.h"

extern char** environ;

namespace plume::cli {

namespace fs = std::filesystem;

std::string findFfmpeg(const std::string& explicitPath) {
    if (!explicitPath.empty()) return ::access(explicitPath.c_str(), X_OK) == 0 ? explicitPath : "";
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "/usr/bin:/bin");
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "ffmpeg";
        if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
    return {};
}

void encodeMovie(const std::vector<fs::path>& frames, const fs::path& movie, double fps,
                 const std::string& ffmpegPath) {
    if (frames.empty()) throw plume::Error("--movie: no frames to encode");
    if (!(fps > 0 && fps <= 1000)) throw plume::Error("--movie-fps must lie in (0, 1000]");
    const std::string ffmpeg = findFfmpeg(ffmpegPath);
    if (ffmpeg.empty())
        throw plume::Error(
            ffmpegPath.empty()
                ? std::string("--movie needs the ffmpeg program, which is not on PATH (Debian: "
                              "apt-get install ffmpeg); -o DIR/ writes the PNG frames")
                : "--ffmpeg " + ffmpegPath + ": not an executable program");
    std::error_code ec;
    const fs::path folder = movie.has_parent_path() ? movie.parent_path() : fs::path(".");
    fs::create_directories(folder, ec);
    // Every temporary beside the movie is new and uniquely named (mkdtemp, mkstemps): nothing
    // that was there before is removed or overwritten (issue 12).
    auto unique = [&](const std::string& suffix, bool folderToo) {
        // mkdtemp wants the X's last; mkstemps keeps the suffix (ffmpeg picks the format by it).
        const std::string base = "." + movie.filename().string();
        std::string name =
            (folder / (folderToo ? base + suffix + "-XXXXXX" : base + "-XXXXXX" + suffix)).string();
        const bool ok = folderToo ? ::mkdtemp(name.data()) != nullptr : [&] {
            const int fd = ::mkstemps(name.data(), int(suffix.size()));
            return fd >= 0 && ::close(fd) == 0;
        }();
        if (!ok)
            throw plume::Error(
                movie.string() +
                ": cannot make a temporary file beside the movie: " + std::strerror(errno));
        return fs::path(name);
    };
    // The frames as a numbered sequence of links for ffmpeg's image2 input: exactly one video
    // frame per picture, whatever the pictures are called.
    const fs::path list = unique(".links", true);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%08zu.png", i);
        fs::create_symlink(fs::absolute(frames[i]), list / name, ec);
        if (ec) {
            fs::remove_all(list, ec);
            throw plume::Error((list / name).string() + ": cannot link the frame: " + ec.message());
        }
    }
    const std::string ext = movie.extension().string();
    fs::path tmp, log;
    try {
        tmp = unique(".partial" + ext, false);  // ffmpeg -y writes over our own empty file
        log = unique(".ffmpeg.log", false);
    } catch (...) {
        fs::remove_all(list, ec);
        if (!tmp.empty()) fs::remove(tmp, ec);
        throw;
    }
    std::vector<std::string> args{ffmpeg,
                                  "-y",
                                  "-hide_banner",
                                  "-loglevel",
                                  "error",
                                  "-framerate",
                                  std::to_string(fps),
                                  "-start_number",
                                  "0",
                                  "-i",
                                  (list / "%08d.png").string()};
    if (ext == ".mp4" || ext == ".mov" ||
        ext == ".mkv")  // even sizes and a pixel format players accept
        for (const char* a :
             {"-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"})
            args.push_back(a);
    args.push_back(tmp.string());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    int status = 0;
    if (rc == 0) {
        while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
    }
    std::string output;
    {
        std::ifstream in(log);
        std::stringstream s;
        s << in.rdbuf();
        output = s.str();
    }
    fs::remove_all(list, ec);
    fs::remove(log, ec);
    if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fs::remove(tmp, ec);
        if (output.size() > 600) output = "..." + output.substr(output.size() - 600);
        throw plume::Error(movie.string() + ": ffmpeg (" + ffmpeg + ") failed" +
                           (rc != 0 ? std::string(": ") + std::strerror(rc) : std::string()) +
                           (output.empty() ? std::string() : ":\n" + output));
    }
    fs::rename(tmp, movie, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw plume::Error(movie.string() +
                           ": cannot move the encoded movie into place: " + ec.message());
    }
}

}  // namespace plume::cli
