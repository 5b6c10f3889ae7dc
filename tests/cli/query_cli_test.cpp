// SPDX-License-Identifier: MIT
// plume info --query: the matches with all their attributes, the one bad particle among many
// (a NaN speed, and one with a NaN position that the read drops but the query still names by
// id), --follow across steps, bad queries and flags as clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "CliRun.h"
#include "plume/ingest/H5PartWriter.h"
#include "plume/render/Image.h"

using namespace plume;
using plume::test::runPlume;

namespace {

// 3 steps of 1000 particles, ids 500.. ; in step 1 particle id 742 has a NaN speed and id 901
// a NaN x position; particle 600 moves fastest in step 0.
std::string writeFile() {
    const auto path = (test::scratch() / "query.h5part").string();
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 1.0);
    const std::size_t n = 1000;
    std::vector<double> xyz(3 * n);
    std::vector<float> speed(n);
    std::vector<std::int64_t> ids(n);
    for (std::size_t s = 0; s < 3; ++s) {
        for (std::size_t i = 0; i < n; ++i) {
            ids[i] = std::int64_t(500 + i);
            xyz[3 * i] = double(i) / n + 0.1 * double(s);
            xyz[3 * i + 1] = double((i * 7) % n) / n;
            xyz[3 * i + 2] = double((i * 13) % n) / n;
            speed[i] = float(i % 50) * 0.01f;
        }
        speed[100] = 9.f;  // id 600
        if (s == 1) speed[242] = std::nanf(""), xyz[3 * 401] = std::nan("");
        const ingest::H5PartWriter::Field fields[] = {{"speed", 1, speed}};
        w.writeStep(s, double(s), std::span<const double>(xyz), ids, fields);
    }
    w.commit();
    return path;
}

}  // namespace

TEST(QueryCli, FindsTheBadParticlesIncludingADroppedOne) {
    const std::string file = writeFile();
    const auto r = runPlume("info " + file + " --query nonfinite --step 1 --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& st = j["steps"][0];
    EXPECT_EQ(st["count"], 999);
    EXPECT_EQ(st["dropped"], 1);
    EXPECT_EQ(st["matches"], 1);
    EXPECT_EQ(st["droppedMatches"], 1);
    ASSERT_EQ(st["particles"].size(), 2u);
    EXPECT_EQ(st["particles"][0]["id"], 901);
    EXPECT_EQ(st["particles"][0]["dropped"], "non-finite position");
    EXPECT_EQ(st["particles"][0]["position"][0], "nan");
    EXPECT_EQ(st["particles"][1]["id"], 742);
    EXPECT_EQ(st["particles"][1]["attributes"]["speed"], "nan");
    // The table says the same in words.
    const auto t = runPlume("info " + file + " --query 'nonfinite' --step 1");
    ASSERT_EQ(t.rc, 0) << t.err;
    EXPECT_NE(t.out.find(
                  "1 of 999 particles match; 1 of 1 rows dropped at read (NaN/Inf position) match"),
              std::string::npos)
        << t.out;
    EXPECT_NE(t.out.find("id 901  DROPPED (non-finite position)"), std::string::npos) << t.out;
}

TEST(QueryCli, TopAndFollowAcrossSteps) {
    const std::string file = writeFile();
    const auto r =
        runPlume("info " + file + " --query 'top 1 by speed' --steps 0:2 --follow --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["steps"].size(), 3u);
    for (std::size_t s = 0; s < 3; ++s) {
        const auto& p = j["steps"][s]["particles"];
        ASSERT_EQ(p.size(), 1u) << s;
        EXPECT_EQ(p[0]["id"], 600) << s;
        EXPECT_NEAR(p[0]["position"][0].get<double>(), 0.1 + 0.1 * double(s), 1e-6)
            << "it moves in x";
    }
    const auto id = runPlume("info " + file + " --query 'id == 901' --steps 0:2 --follow");
    ASSERT_EQ(id.rc, 0) << id.err;
    EXPECT_NE(id.out.find("id 901  DROPPED"), std::string::npos)
        << "followed into step 1 where it is dropped: " << id.out;
}

TEST(QueryCli, BadQueriesAndFlagsAreClearErrors) {
    const std::string file = writeFile();
    auto r = runPlume("info " + file + " --query 'speed >'");
    EXPECT_EQ(r.rc, 2);  // a malformed command line
    EXPECT_NE(r.err.find("at column 8: expected a number after '>'"), std::string::npos) << r.err;
    r = runPlume("info " + file + " --query 'pressure > 1'");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no attribute 'pressure' in this step; it has: speed"), std::string::npos)
        << r.err;
    r = runPlume("info " + file + " --query 'x < 0' --steps 2:9");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("outside the sequence"), std::string::npos) << r.err;
    r = runPlume("info " + file + " --follow");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("go with --query"), std::string::npos) << r.err;
}

namespace {

// Pixels in the highlight colour (magenta: ParticleRenderer's kHighlightColour, shaded).
std::size_t highlighted(const std::filesystem::path& png) {
    const render::Image img = render::readPng(png);
    std::size_t n = 0;
    for (std::size_t p = 0; p < img.rgba.size(); p += 4)
        n += img.rgba[p] > 120 && img.rgba[p + 1] < 90 && img.rgba[p + 2] > 90 &&
             img.rgba[p] > 1.2 * img.rgba[p + 2];
    return n;
}

std::string view(const std::string& file, const std::string& extra,
                 const std::filesystem::path& png) {
    const std::string cmd = "xvfb-run -a -s '-screen 0 800x600x24' " + std::string(PLUME_BINARY) +
                            " view " + file +
                            " --mode spheres --steps 0:0 --frames 40 --screenshot " + png.string() +
                            " --cache " + (test::scratch() / "query-view-cache").string() + " " +
                            extra + " >" + (test::scratch() / "query-view.out").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) && WEXITSTATUS(status) == 0
               ? ""
               : test::slurp(test::scratch() / "query-view.out");
}

}  // namespace

TEST(QueryCli, ViewerHighlightsTheMatches) {
    const std::string file = writeFile();
    const auto plain = test::scratch() / "query-plain.png",
               found = test::scratch() / "query-found.png";
    ASSERT_EQ(view(file, "", plain), "");
    ASSERT_EQ(view(file, "--query 'top 50 by speed'", found), "");
    EXPECT_EQ(highlighted(plain), 0u);
    EXPECT_GT(highlighted(found), 20u);
    // A bad query fails before the window opens, naming the column.
    const auto r = runPlume("view " + file + " --query 'speed >' --frames 1");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("at column 8"), std::string::npos) << r.err;
}

TEST(QueryCli, RenderHighlightsInEveryMode) {
    const std::string file = writeFile();
    const std::string cache = " --cache " + (test::scratch() / "query-render-cache").string();
    for (const std::string mode : {"volume", "spheres", "points"}) {
        SCOPED_TRACE(mode);
        const auto plain = test::scratch() / ("query-" + mode + "-plain.png");
        const auto found = test::scratch() / ("query-" + mode + "-found.png");
        auto r = runPlume("render " + file + " --mode " + mode + " --size 200x150 -o " +
                          plain.string() + cache);
        ASSERT_EQ(r.rc, 0) << r.err;
        r = runPlume("render " + file + " --mode " + mode +
                     " --size 200x150 --query 'top 50 by speed' -o " + found.string() + cache);
        ASSERT_EQ(r.rc, 0) << r.err;
        EXPECT_NE(r.out.find("query 'top 50 by speed' highlights 50 particles"), std::string::npos)
            << r.out;
        EXPECT_EQ(highlighted(plain), 0u);
        EXPECT_GT(highlighted(found), 10u);
    }
    const auto r = runPlume("render " + file + " --query 'nan(' -o " +
                            (test::scratch() / "x.png").string() + cache);
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("at column 5: expected an attribute name"), std::string::npos) << r.err;
}
