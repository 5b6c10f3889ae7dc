// SPDX-License-Identifier: MIT
// plume render: headless pictures of baked steps (EGL), one PNG per step.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "BakeFlags.h"
#include "CameraFlags.h"
#include "Commands.h"
#include "InfoQuery.h"
#include "Movie.h"
#include "OutputGuard.h"
#include "PreviewFlags.h"
#include "SceneFlags.h"
#include "StepRange.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/cache/Arrows.h"
#include "plume/cache/Preview.h"
#include "plume/cache/StepBaker.h"
#include "plume/render/ArrowRenderer.h"
#include "plume/render/ColourMap.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Headless.h"
#include "plume/render/Overlays.h"
#include "plume/render/Products.h"

namespace plume::cli {

namespace {

std::pair<int, int> parseSize(const std::string& text) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> w >> x >> h) || x != 'x' || (in >> extra) || w <= 0 || h <= 0 || w > 16384 ||
        h > 16384)
        throw plume::UsageError("--size '" + text +
                                "': expected WxH, e.g. 800x600 (1 to 16384 each)");
    return {w, h};
}

std::string frameName(std::size_t step) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%06zu.png", step);
    return name;
}

}  // namespace

namespace {

/// The time label, triad and outline the scene asks for, into the picture.
void drawOverlays(render::Image& img, const render::FrameRenderer& fr, const render::Scene& scene,
                  const std::string& label) {
    if (!scene.overlays.timeLabel && !scene.overlays.axes && !scene.overlays.outline) return;
    double lo[3], hi[3], origin[3];
    fr.bounds(scene, lo, hi, origin);
    const int scale = render::overlayScale(img.width, img.height);
    const render::ViewSetup view = fr.view(scene, double(img.width) / double(img.height));
    render::drawOverlays(
        img,
        render::overlayGeometry(scene, view, lo, hi, origin, img.width, img.height, label, scale),
        scale);
}

/// The step's arrows (from the disk cache, else computed) onto the GPU, and what they are.
/// False when they could not be made (said on stderr; the picture is drawn without them).
bool printArrows(std::size_t i, cache::ArrowBaker& baker, render::ArrowRenderer& gl,
                 const render::ArrowStyle& style) {
    std::vector<std::string> warnings;
    const std::size_t before = baker.computed();
    cache::TrajectoryArrows a;
    try {
        a = baker.get(i, &warnings);
    } catch (
        const std::exception& e) {  // e.g. a bad step in the window: this picture without arrows
        std::fprintf(stderr, "warning: step %zu: no trajectory arrows: %s\n", i, e.what());
        gl.upload(a);
        return false;
    }
    const bool computed = baker.computed() != before;
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    gl.upload(a);
    const cache::ArrowParams& p = baker.params();
    std::printf(
        "  step %zu: arrows %zu of %zu clusters (window %zu of %zu, threshold %.4g, min length "
        "%.4g, min cluster %zu, "
        "width %.4g): %zu pathlines, %zu missing in the window, %zu too short, %zu clusters "
        "dropped; %s\n",
        i, a.count(), a.clusters, a.window, p.window, p.threshold, p.minLength, p.minClusterSize,
        style.width, a.pathlines, a.missing, a.tooShort, a.droppedClusters,
        computed ? ("read, matched and clustered in " + std::to_string(baker.lastSeconds()) + " s")
                       .c_str()
                 : "from the disk cache");
    return true;
}

}  // namespace

namespace {

struct RenderArgs {
    std::string file, demo, scene, steps, out, size = "800x600", saveScene, query, movie, ffmpeg;
    double movieFps = 30;
    bool preview = false;
    PreviewFlags previewFlags;
    std::optional<std::size_t> step;
    VolumeFlags volume;
    DatasetFlags dataset;
    BakeFlags bake;
    ParticleFlags particles;
    CameraFlags camera;
};

void addRenderFlags(CLI::App& cmd, RenderArgs& a) {
    cmd.add_option("FILE", a.file, "Particle file (or folder / pattern of a series)");
    cmd.add_option("--demo", a.demo,
                   "Render a built-in demo (karman, jet, dambreak) instead of a file");
    cmd.add_option("--scene", a.scene, "Scene file (JSON, docs/SCENE.md); flags below override it");
    cmd.add_option("--step", a.step, "The step to render (default: the first)");
    cmd.add_option("--steps", a.steps,
                   "A range a:b (inclusive), a: or :b: one PNG per step into -o DIR");
    cmd.add_option("-o,--out", a.out,
                   "Output PNG, or a folder for a range (optional with --movie)");
    cmd.add_option("--movie", a.movie,
                   "Also encode the range as a movie (e.g. out.mp4) with the ffmpeg program");
    cmd.add_option("--movie-fps", a.movieFps, "Movie frames per second")->capture_default_str();
    cmd.add_option("--ffmpeg", a.ffmpeg, "The ffmpeg program to use (default: ffmpeg on PATH)");
    cmd.add_option("--size", a.size, "Image size WxH")->capture_default_str();
    cmd.add_flag("--preview", a.preview,
                 "Write the preview instead (a subsample at a coarser voxel, cached; said on "
                 "stderr): not the exact bake");
    a.previewFlags.add(cmd);
    a.volume.add(cmd);
    cmd.add_option("--query", a.query,
                   "Highlight the particles matching EXPR (docs/CLI.md), in every mode");
    cmd.add_option("--save-scene", a.saveScene, "Write the effective scene as JSON");
    a.dataset.add(cmd);
    a.bake.add(cmd);
    a.particles.add(cmd);
    a.camera.add(cmd);
}

/// Malformed or contradictory flags, before any file is opened.
void checkRenderFlags(const RenderArgs& a) {
    if (a.step && !a.steps.empty())
        throw plume::UsageError("--step and --steps exclude each other");
    const bool movie = !a.movie.empty();
    if (a.out.empty() && !movie)
        throw plume::UsageError("-o (an output PNG, or a folder for a range) is required");
    if (movie) {  // checked before any work
        if (std::filesystem::path(a.out).extension() == ".png")
            throw plume::UsageError(
                "with --movie, -o names the folder that keeps the frames, not a PNG");
        if (!(a.movieFps > 0 && a.movieFps <= 1000))
            throw plume::Error("--movie-fps must lie in (0, 1000]");
        if (findFfmpeg(a.ffmpeg).empty())
            throw plume::Error(a.ffmpeg.empty()
                                   ? "--movie needs the ffmpeg program, which is not on PATH "
                                     "(Debian: apt-get install ffmpeg); -o DIR/ writes the frames"
                                   : "--ffmpeg " + a.ffmpeg + ": not an executable program");
    }
}

/// Where the pictures go: every output checked against the inputs before any work, the frames
/// folder made (a hidden one beside a movie, removed afterwards, also when a bake or the
/// encoder fails).
struct FrameOutputs {
    std::filesystem::path framesDir, movieFile;
    struct RemoveTemporary {
        std::filesystem::path dir;
        ~RemoveTemporary() {
            std::error_code ec;
            if (!dir.empty()) std::filesystem::remove_all(dir, ec);
        }
    } removeFrames;
};

std::unique_ptr<FrameOutputs> prepareOutputs(const RenderArgs& a, const ingest::Dataset& ds,
                                             const render::Scene& scene, const StepRange& range,
                                             bool many, bool movie) {
    // The frames of a movie go to -o DIR when given, else to a new hidden folder beside the
    // movie, removed afterwards.
    const std::filesystem::path movieFile = a.movie;
    const std::filesystem::path movieFolder =
        movieFile.has_parent_path() ? movieFile.parent_path() : std::filesystem::path(".");
    const bool temporaryFrames = a.out.empty();
    std::filesystem::path framesDir = a.out;

    // Every output against the inputs (each series member, the cache folder) and for a folder
    // that accepts it, before any work (issue 12): the scene is written and the bake starts
    // only after this. A frames folder may be the series' own folder; no frame may be a member.
    // The --scene file is an input too, except that --save-scene may update it.
    std::vector<std::string> inputs = ds.files();
    const OutputGuard sceneGuard(inputs, a.bake.cacheRoot());
    if (!a.scene.empty()) inputs.push_back(a.scene);
    const OutputGuard guard(inputs, a.bake.cacheRoot());
    if (!many) guard.checkFile({"-o", "the PNG", a.out});
    if (many && !temporaryFrames) {
        guard.checkFolder({"-o", "the frames folder", framesDir});
        for (std::size_t i = range.first; i <= range.last; ++i)
            guard.checkFile({"-o", "the frame", framesDir / frameName(i)}, false);
    }
    if (movie) {  // its folder is made when missing
        guard.checkFile({"--movie", "the movie", movieFile}, false);
        guard.checkFolder({"--movie", "the movie's folder", movieFolder});
    }
    if (!a.saveScene.empty()) sceneGuard.checkFile({"--save-scene", "the scene file", a.saveScene});
    {
        std::vector<Output> named;
        if (!a.out.empty()) named.push_back({"-o", many ? "the frames folder" : "the PNG", a.out});
        if (movie) named.push_back({"--movie", "the movie", movieFile});
        if (!a.saveScene.empty()) named.push_back({"--save-scene", "the scene file", a.saveScene});
        OutputGuard::refuseCollisions(named);
    }

    if (!a.saveScene.empty()) render::saveScene(scene, a.saveScene);
    if (many && temporaryFrames) {
        std::error_code ec;
        std::filesystem::create_directories(movieFolder, ec);
        if (ec)
            throw plume::Error("cannot write the movie " + movieFile.string() +
                               " (--movie): " + ec.message());
        std::string dir =
            (movieFolder / ("." + movieFile.filename().string() + ".frames-XXXXXX")).string();
        if (!::mkdtemp(dir.data()))
            throw plume::Error("cannot make a folder for the frames beside the movie " +
                               movieFile.string() + ": " + std::strerror(errno));
        framesDir = dir;
    } else if (many) {
        std::error_code ec;
        std::filesystem::create_directories(framesDir, ec);
        if (ec)
            throw plume::Error("cannot write the frames folder " + framesDir.string() +
                               " (-o): " + ec.message());
    }
    auto out = std::make_unique<FrameOutputs>();
    out->framesDir = framesDir;
    out->movieFile = movieFile;
    out->removeFrames.dir = many && temporaryFrames ? framesDir : std::filesystem::path();
    return out;
}

/// What is drawn and how it is normalised, under the command's title.
void printSceneLines(const render::Scene& scene, const cache::ProductRequest& products,
                     double reference, const std::string& refFrom) {
    if (!scene.needsDensity()) {
        const auto& p = scene.particles;
        std::printf(
            "  mode     %s, colour %s, radius %s%s, shading %s, depth silhouettes %s\n",
            render::renderModeName(scene.mode),
            p.colourAttribute.empty() ? "(uniform)" : p.colourAttribute.c_str(),
            p.radiusAttribute.empty() ? (p.radius > 0 ? std::to_string(p.radius).c_str() : "auto")
                                      : p.radiusAttribute.c_str(),
            p.tensorAttribute.empty() ? "" : (", ellipsoids from " + p.tensorAttribute).c_str(),
            render::shadingName(p.shading), scene.depthSilhouettes.enabled ? "on" : "off");
    } else
        std::printf(
            "  scene    %s, shading %s, silhouettes %s, emphasis [%g, %g] alpha %g/%g, ray step %g "
            "voxels\n",
            scene.colourMap.c_str(), render::shadingName(scene.shading),
            scene.silhouettes ? "on" : "off", scene.emphasis.rhoMin, scene.emphasis.rhoMax,
            scene.emphasis.alpha1, scene.emphasis.alpha2, scene.rayStep);
    if (scene.needsDensity())
        std::printf("  density  normalised by %.6g (max over %s)%s\n", reference, refFrom.c_str(),
                    products.gradient       ? ", gradient baked"
                    : scene.needsGradient() ? ", gradient from central differences of the bricks"
                                            : ", no gradient (not needed)");
    else
        std::printf("  density  not baked (not needed in %s mode)\n",
                    render::renderModeName(scene.mode));
    if (const auto& ao = products.occlusion)
        std::printf("  ambient occlusion  %d directions, distance %.4g, strength %g, from %s\n",
                    ao->samples, ao->distance, scene.ambientOcclusion.strength,
                    scene.needsDensity() ? "the step's density (AO voxel 2h)"
                                         : "a density baked for it alone (voxel 2h)");
}

void runRender(const RenderArgs& a, int& exitCode) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    auto since = [](Clock::time_point t) {
        return std::chrono::duration<double>(Clock::now() - t).count();
    };
    checkRenderFlags(a);
    const bool movie = !a.movie.empty();
    render::Scene scene = a.scene.empty() ? render::Scene{} : render::loadScene(a.scene);
    a.volume.apply(scene);
    a.particles.apply(scene);
    const auto [width, height] = parseSize(a.size);

    std::optional<ingest::Query> query;  // parsed first: a bad query fails before any work
    if (!a.query.empty()) query = parseQueryFlag(a.query);
    const ingest::BakePlanOptions planOptions = a.bake.planOptions();
    const std::string file = a.bake.inputPath(a.file, a.demo);
    cache::Workspace ws(a.bake.workspace(file, a.dataset.options()));
    const ingest::Dataset& ds = ws.dataset();
    // A movie without a range plays every step.
    const std::string rangeText = !a.steps.empty()     ? a.steps
                                  : (movie && !a.step) ? std::string("0:")
                                                       : "";
    // The step a scene file was saved at, unless --step / --steps say otherwise.
    const std::size_t oneStep = a.step.value_or(scene.step.value_or(0));
    const StepRange range = rangeText.empty()
                                ? parseStepRange(std::to_string(oneStep), ds.stepCount(),
                                                 a.step ? "--step" : "the scene's step")
                                : parseStepRange(rangeText, ds.stepCount());
    const bool many = !rangeText.empty() || movie;
    // One PNG named for a range would silently become a folder of that name.
    if (many && !a.out.empty() && std::filesystem::path(a.out).extension() == ".png")
        throw plume::UsageError(
            "-o " + a.out + " names a PNG, but --steps " + a.steps +
            " makes one picture per step: give a folder (-o DIR), or --step N for one picture");
    a.camera.apply(scene, ds, !a.scene.empty());
    const std::unique_ptr<FrameOutputs> outputs = prepareOutputs(a, ds, scene, range, many, movie);
    const std::filesystem::path& framesDir = outputs->framesDir;
    const std::filesystem::path& movieFile = outputs->movieFile;
    std::vector<std::filesystem::path> frames;

    const ingest::BakePlan& plan = ws.plan(planOptions);
    // One camera for every picture: fitted to the robust extent of the range (or its first step).
    a.camera.frameScene(scene, ds, range, 0.5 * plan.radius);
    cache::DiskCache& disk = ws.disk();
    // Only what the scene calls for: a density only in volume mode, a gradient only when it
    // shades or draws silhouettes, the particles (and just their drawn attributes) only in
    // the particle modes.
    cache::ProductRequest products = render::productsFor(scene, plan, a.bake.bricks());
    products.arrows.reset();  // drawn and reported step by step below (printArrows)
    if (query && !products.particles)
        products.particles = cache::ParticleRequest{};  // volume mode: positions for the markers
    if (a.preview && (!products.density || products.particles || products.occlusion))
        throw plume::UsageError(
            "--preview previews the density of volume mode alone: not with a particle mode, "
            "--query or ambient occlusion");
    // --preview: every step's preview (PreviewBaker) instead of its exact bake, which is left
    // undone (and its keys untouched).
    std::optional<cache::PreviewBaker> preview;
    if (a.preview) preview.emplace(ds, plan, a.previewFlags.params(), &disk, ws.backend());
    // One picture: its cache entry is written after the PNG (time to the first picture).
    cache::StepBaker baker = ws.baker(products, false, !many);
    printWarnings(ws.warnings());
    // Trajectory arrows (issue 7) only when the scene turns them on: none read, matched or
    // clustered otherwise. Cached beside the .vdb files per window and thresholds.
    std::optional<cache::ArrowBaker> arrowBaker;
    if (scene.arrows.enabled)
        arrowBaker.emplace(ds, plan, render::arrowParams(scene.arrows, plan.radius), &disk);

    // Bake (or load) every step first: one normalisation for the whole range, so colours
    // do not jump between the pictures of a sequence.
    std::vector<cache::BakedStep> steps;
    std::optional<cache::StepStore> pendingStore;  // of the one step, when deferred
    std::vector<double> bakeSeconds;
    double seen = 0;
    for (std::size_t i = range.first; i <= range.last; ++i) {
        const auto tb = Clock::now();
        if (preview) {
            cache::PreviewOutcome p = preview->get(i);
            for (const std::string& w : p.warnings)
                std::fprintf(stderr, "warning: %s\n", w.c_str());
            std::fprintf(stderr, "note: %s\n", previewNote(i, preview->params(), p).c_str());
            bakeSeconds.push_back(since(tb));
            seen = std::max(seen, p.step.meta.maxDensity);
            steps.push_back(many ? cache::BakedStep{} : std::move(p.step));
            continue;
        }
        cache::StepOutcome o = baker.get(i);
        for (const std::string& w : o.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        bakeSeconds.push_back(since(tb));
        seen = std::max(seen, o.step.meta.maxDensity);
        if (many) {
            // Long ranges: keep only the maximum now, reload each step when drawing it.
            steps.emplace_back();
        } else {
            steps.push_back(std::move(o.step));
            pendingStore = std::move(o.pendingStore);
        }
    }
    double reference = seen;
    std::string refFrom = "the rendered steps";
    if (scene.densityReference)
        reference = *scene.densityReference, refFrom = "the scene";
    else if (const auto all = ws.allStepsMax())
        reference = *all, refFrom = "all steps";
    else if (preview)
        refFrom = "the previews of the rendered steps";

    render::HeadlessRenderer gpu;
    for (const ingest::AttributeInfo& attr : ds.attributes())
        if (attr.name == scene.particles.colourAttribute && attr.components > 1)
            gpu.frame().setColourIsVector(true);
    std::unique_ptr<render::ArrowRenderer> arrowsGl;
    std::size_t arrowFailures = 0;
    const render::ArrowStyle arrowStyle = render::arrowStyle(scene.arrows, plan.radius);
    if (arrowBaker) {
        arrowsGl = std::make_unique<render::ArrowRenderer>();
        gpu.frame().addGeometryPass([&](const render::Scene&, const render::ViewSetup& v, int,
                                        int) { arrowsGl->draw(v, arrowStyle); });
    }
    std::printf("plume render: %s, steps %zu..%zu at %dx%d on %s\n", file.c_str(), range.first,
                range.last, width, height, gpu.device().c_str());
    printSceneLines(scene, products, reference, refFrom);
    if (preview)
        std::printf("  preview  %s (voxel %.4g): PREVIEW pictures, not the exact bake\n",
                    preview->params().describe().c_str(), preview->voxelSize());
    for (std::size_t i = range.first; i <= range.last; ++i) {
        cache::BakedStep& s = steps[i - range.first];
        if (many) s = preview ? preview->get(i).step : baker.get(i).step;
        gpu.frame().upload(s);
        if (query) {
            std::size_t n = 0;
            gpu.frame().setHighlight(queryMask(ds, i, *query, &n));
            std::printf("  step %zu: query '%s' highlights %zu particles\n", i,
                        query->text().c_str(), n);
        }
        if (arrowBaker && !printArrows(i, *arrowBaker, *arrowsGl, arrowStyle)) arrowFailures++;
        render::Image img = gpu.frame().render(scene, width, height, reference);
        drawOverlays(img, gpu.frame(), scene,
                     render::timeLabel(s.meta.time, i, range.first, range.last));
        const std::filesystem::path out =
            many ? framesDir / frameName(i) : std::filesystem::path(a.out);
        render::writePng(img, out);
        frames.push_back(out);
        const auto& st = gpu.frame().stats();
        std::printf(
            "  step %zu: %s %.3f s, upload %.3f s (%zu bricks, %zu particles, %.1f MiB), render "
            "%.3f s -> %s\n",
            i,
            preview                ? "PREVIEW"
            : scene.needsDensity() ? "bake/load"
                                   : "read",
            bakeSeconds[i - range.first], st.uploadSeconds, gpu.frame().volume().stats().bricks,
            gpu.frame().particles().count(), plume::toMiB(double(st.gpuBytes)), st.frameSeconds,
            out.string().c_str());
        if (pendingStore) {
            const auto ts = Clock::now();
            std::vector<std::string> storeWarnings;
            const std::size_t bytes = baker.store(s, *pendingStore, &storeWarnings);
            for (const std::string& w : storeWarnings)
                std::fprintf(stderr, "warning: %s\n", w.c_str());
            std::printf(
                "  step %zu: stored in the disk cache after the picture (%.1f MiB, %.3f s)\n", i,
                plume::toMiB(double(bytes)), since(ts));
            pendingStore.reset();
        }
        if (many) s = {};
    }
    if (movie) {
        const auto tm = Clock::now();
        encodeMovie(frames, movieFile, a.movieFps, a.ffmpeg);
        std::printf("  movie    %zu frames at %g fps -> %s (%.2f s)\n", frames.size(), a.movieFps,
                    movieFile.string().c_str(), since(tm));
    }
    std::printf("done in %.2f s\n", since(t0));
    exitCode = arrowFailures ? 1 : 0;  // as plume bake: the other pictures are written
}

}  // namespace

void addRenderCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Render steps to PNG without a window (EGL)");
    addRenderFlags(*cmd, *args);
    cmd->callback([args, &exitCode] { runRender(*args, exitCode); });
}

}  // namespace plume::cli
