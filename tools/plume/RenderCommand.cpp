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
#include "ParticleFlags.h"
#include "StepRange.h"
#include "plume/Error.h"
#include "plume/cache/Arrows.h"
#include "plume/cache/StepBaker.h"
#include "plume/render/ArrowRenderer.h"
#include "plume/render/ColourMap.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Overlays.h"
#include "plume/render/Products.h"

namespace plume::cli {

namespace {

std::pair<int, int> parseSize(const std::string& text) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> w >> x >> h) || x != 'x' || (in >> extra) || w <= 0 || h <= 0 || w > 16384 || h > 16384)
        throw plume::UsageError("--size '" + text + "': expected WxH, e.g. 800x600 (1 to 16384 each)");
    return {w, h};
}

render::EmphasisRange parseEmphasis(const std::string& text) {
    double v[4];
    char c1 = 0, c2 = 0, c3 = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2] >> c3 >> v[3]) || c1 != ',' || c2 != ',' || c3 != ',' || (in >> extra))
        throw plume::UsageError("--emphasis '" + text + "': expected rhoMin,rhoMax,alpha1,alpha2");
    for (double x : v)
        if (!(x >= 0 && x <= 1)) throw plume::Error("--emphasis '" + text + "': every value must lie in [0, 1]");
    if (v[0] > v[1]) throw plume::Error("--emphasis '" + text + "': rhoMin exceeds rhoMax");
    return {v[0], v[1], v[2], v[3]};
}

std::array<double, 2> parseRange(const std::string& text) {
    double a = 0, b = 0;
    char c = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> a >> c >> b) || c != ',' || (in >> extra) || !std::isfinite(a) || !std::isfinite(b) || !(a < b))
        throw plume::UsageError("--colour-range '" + text + "': expected MIN,MAX with MIN < MAX, percentiles or minmax");
    return {a, b};
}

std::string frameName(std::size_t step) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%06zu.png", step);
    return name;
}

}  // namespace

/// The particle flags `plume render` and `plume view` share (issue 8).
void ParticleFlags::add(CLI::App& cmd) {
    cmd.add_option("--mode", mode, "volume, spheres or points");
    cmd.add_option("--colour-by,--color-by", colourBy, "Particle attribute that drives the colour (NAME, NAME[k]; a vector's magnitude)");
    cmd.add_option("--colour-range,--color-range", colourRange,
                   "Colour range: MIN,MAX (fixed), percentiles (the step's 1st to 99th, the default) or minmax");
    cmd.add_option("--sphere-radius", sphereRadius, "Sphere radius, world units (default: half the mean particle spacing)");
    cmd.add_option("--radius-by", radiusBy, "Per-particle radius attribute (world units)");
    cmd.add_option("--tensor", tensor, "Symmetric tensor attribute (6 or 9 components): ellipsoids");
    cmd.add_option("--particle-shading", shading, "none, phong or gooch for spheres");
    cmd.add_option("--point-size", pointSize, "Point size in pixels (points mode)");
    cmd.add_flag("--depth-silhouettes", depthSilhouettes, "Image-space silhouettes (Laplacian of the linear depth)");
    cmd.add_option("--depth-threshold", depthThreshold, "Silhouette threshold, fraction of the data's bounding radius");
    cmd.add_flag("--no-legend", noLegend, "No colour legend in the picture");
}

void ParticleFlags::apply(render::Scene& scene) const {
    if (!mode.empty()) scene.mode = render::parseRenderMode(mode);
    if (!colourBy.empty()) scene.particles.colourAttribute = colourBy;
    if (colourRange == "percentiles" || colourRange == "minmax") {
        scene.particles.colourRange.reset();
        scene.particles.autoRange = colourRange == "minmax" ? render::AutoRange::MinMax : render::AutoRange::Percentiles;
    } else if (!colourRange.empty()) {
        scene.particles.colourRange = parseRange(colourRange);
    }
    if (sphereRadius) {
        if (!(*sphereRadius > 0 && std::isfinite(*sphereRadius))) throw plume::Error("--sphere-radius must be positive");
        scene.particles.radius = *sphereRadius;
    }
    if (!radiusBy.empty()) scene.particles.radiusAttribute = radiusBy;
    if (!tensor.empty()) scene.particles.tensorAttribute = tensor;
    if (!shading.empty()) scene.particles.shading = render::parseShading(shading);
    if (pointSize) {
        if (!(*pointSize >= 1 && *pointSize <= 64)) throw plume::Error("--point-size must lie in [1, 64] pixels");
        scene.particles.pointSize = *pointSize;
    }
    if (depthSilhouettes) scene.depthSilhouettes.enabled = true;
    if (depthThreshold) {
        if (!(*depthThreshold >= 0 && *depthThreshold <= 10)) throw plume::Error("--depth-threshold must lie in [0, 10]");
        scene.depthSilhouettes.threshold = *depthThreshold;
    }
    if (noLegend) scene.particles.legend = false;
    // Not silently ignored (issue 19): the volume is coloured by density alone for now.
    if (!colourBy.empty() && scene.mode == render::RenderMode::Volume)
        std::fprintf(stderr, "warning: --colour-by %s is not supported in volume mode yet (the volume is coloured by "
                             "its density); --mode spheres or points colours the particles by it\n",
                     colourBy.c_str());
}

namespace {

/// The time label, triad and outline the scene asks for, into the picture.
void drawOverlays(render::Image& img, const render::FrameRenderer& fr, const render::Scene& scene, const std::string& label) {
    if (!scene.overlays.timeLabel && !scene.overlays.axes && !scene.overlays.outline) return;
    double lo[3], hi[3], origin[3];
    fr.bounds(scene, lo, hi, origin);
    const int scale = render::overlayScale(img.width, img.height);
    const render::ViewSetup view = fr.view(scene, double(img.width) / double(img.height));
    render::drawOverlays(img, render::overlayGeometry(scene, view, lo, hi, origin, img.width, img.height, label, scale), scale);
}

/// The step's arrows (from the disk cache, else computed) onto the GPU, and what they are.
/// False when they could not be made (said on stderr; the picture is drawn without them).
bool printArrows(std::size_t i, cache::ArrowBaker& baker, render::ArrowRenderer& gl, const render::ArrowStyle& style) {
    std::vector<std::string> warnings;
    const std::size_t before = baker.computed();
    cache::TrajectoryArrows a;
    try {
        a = baker.get(i, &warnings);
    } catch (const std::exception& e) {  // e.g. a bad step in the window: this picture without arrows
        std::fprintf(stderr, "warning: step %zu: no trajectory arrows: %s\n", i, e.what());
        gl.upload(a);
        return false;
    }
    const bool computed = baker.computed() != before;
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    gl.upload(a);
    const cache::ArrowParams& p = baker.params();
    std::printf("  step %zu: arrows %zu of %zu clusters (window %zu of %zu, threshold %.4g, min length %.4g, min cluster %zu, "
                "width %.4g): %zu pathlines, %zu missing in the window, %zu too short, %zu clusters dropped; %s\n",
                i, a.count(), a.clusters, a.window, p.window, p.threshold, p.minLength, p.minClusterSize, style.width,
                a.pathlines, a.missing, a.tooShort, a.droppedClusters,
                computed ? ("read, matched and clustered in " + std::to_string(baker.lastSeconds()) + " s").c_str() : "from the disk cache");
    return true;
}

}  // namespace

void addRenderCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::string file, demo, scene, steps, out, size = "800x600", saveScene, query, movie, ffmpeg;
        double movieFps = 30;
        std::optional<std::size_t> step;
        std::string colourMap, shading, emphasis;
        std::optional<double> rayStep, reference, skipOpacity;
        bool silhouettes = false, noSilhouettes = false, noSkip = false, arrows = false, ao = false;
        bool noPreintegration = false, jitter = false, noJitter = false, moving = false;
        std::optional<int> silhouetteRefine;
        DatasetFlags dataset;
        BakeFlags bake;
        ParticleFlags particles;
        CameraFlags camera;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("render", "Render steps to PNG without a window (EGL)");
    cmd->add_option("FILE", args->file, "Particle file (or folder / pattern of a series)");
    cmd->add_option("--demo", args->demo, "Render a built-in demo (karman, jet, dambreak) instead of a file");
    cmd->add_option("--scene", args->scene, "Scene file (JSON, docs/SCENE.md); flags below override it");
    cmd->add_option("--step", args->step, "The step to render (default: the first)");
    cmd->add_option("--steps", args->steps, "A range a:b (inclusive), a: or :b: one PNG per step into -o DIR");
    cmd->add_option("-o,--out", args->out, "Output PNG, or a folder for a range (optional with --movie)");
    cmd->add_option("--movie", args->movie, "Also encode the range as a movie (e.g. out.mp4) with the ffmpeg program");
    cmd->add_option("--movie-fps", args->movieFps, "Movie frames per second")->capture_default_str();
    cmd->add_option("--ffmpeg", args->ffmpeg, "The ffmpeg program to use (default: ffmpeg on PATH)");
    cmd->add_option("--size", args->size, "Image size WxH")->capture_default_str();
    cmd->add_option("--colour-map,--colormap", args->colourMap, "viridis, magma, inferno, plasma, coolwarm, greys");
    cmd->add_option("--shading", args->shading, "none, phong or gooch");
    cmd->add_option("--emphasis", args->emphasis, "Range of emphasis rhoMin,rhoMax,alpha1,alpha2 (eq. 3)");
    cmd->add_flag("--silhouettes", args->silhouettes, "Silhouettes inside the range of emphasis");
    cmd->add_flag("--no-silhouettes", args->noSilhouettes, "No silhouettes");
    cmd->add_option("--ray-step", args->rayStep, "Ray step in voxels (opacity is corrected for it)");
    cmd->add_flag("--no-skip", args->noSkip, "No empty-space skipping (for comparisons)");
    cmd->add_option("--skip-opacity", args->skipOpacity,
                    "Also skip bricks through which a ray gathers less opacity than this (0: only transparent ones)");
    cmd->add_flag("--no-preintegration", args->noPreintegration, "Point samples instead of pre-integrated segments");
    cmd->add_flag("--jitter", args->jitter, "A per-pixel offset of the ray's samples (fixed: no shimmer)");
    cmd->add_flag("--no-jitter", args->noJitter, "No per-pixel offset of the ray's samples");
    cmd->add_option("--silhouette-refine", args->silhouetteRefine,
                    "Parts a segment near a silhouette is tested in, with real samples (1..16)");
    cmd->add_flag("--moving", args->moving, "The picture the viewer draws while the camera moves (scene key motion)");
    cmd->add_flag("--arrows", args->arrows, "Trajectory arrows (scene key arrows, docs/SCENE.md)");
    cmd->add_flag("--ambient-occlusion", args->ao, "Ambient occlusion (scene key ambientOcclusion, docs/SCENE.md)");
    cmd->add_option("--query", args->query, "Highlight the particles matching EXPR (docs/CLI.md), in every mode");
    cmd->add_option("--density-reference", args->reference, "Fix the density normalisation (raw density units)");
    cmd->add_option("--save-scene", args->saveScene, "Write the effective scene as JSON");
    args->dataset.add(*cmd);
    args->bake.add(*cmd);
    args->particles.add(*cmd);
    args->camera.add(*cmd);

    cmd->callback([args, &exitCode] {
        using Clock = std::chrono::steady_clock;
        const auto t0 = Clock::now();
        auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
        if (args->step && !args->steps.empty()) throw plume::UsageError("--step and --steps exclude each other");
        const bool movie = !args->movie.empty();
        if (args->out.empty() && !movie) throw plume::UsageError("-o (an output PNG, or a folder for a range) is required");
        if (movie) {  // checked before any work
            if (std::filesystem::path(args->out).extension() == ".png")
                throw plume::UsageError("with --movie, -o names the folder that keeps the frames, not a PNG");
            if (!(args->movieFps > 0 && args->movieFps <= 1000)) throw plume::Error("--movie-fps must lie in (0, 1000]");
            if (findFfmpeg(args->ffmpeg).empty())
                throw plume::Error(args->ffmpeg.empty() ? "--movie needs the ffmpeg program, which is not on PATH "
                                                          "(Debian: apt-get install ffmpeg); -o DIR/ writes the frames"
                                                        : "--ffmpeg " + args->ffmpeg + ": not an executable program");
        }

        render::Scene scene = args->scene.empty() ? render::Scene{} : render::loadScene(args->scene);
        if (!args->colourMap.empty()) (void)render::colourMap(args->colourMap), scene.colourMap = args->colourMap;
        if (!args->shading.empty()) scene.shading = render::parseShading(args->shading);
        if (!args->emphasis.empty()) scene.emphasis = parseEmphasis(args->emphasis);
        if (args->silhouettes) scene.silhouettes = true;
        if (args->noSilhouettes) scene.silhouettes = false;
        if (args->rayStep) {
            if (!(*args->rayStep >= 0.01 && *args->rayStep <= 16)) throw plume::Error("--ray-step must lie in [0.01, 16] voxels");
            scene.rayStep = *args->rayStep;
        }
        if (args->noSkip) scene.emptySpaceSkipping = false;
        if (args->skipOpacity) {
            if (!(*args->skipOpacity >= 0 && *args->skipOpacity <= 1)) throw plume::Error("--skip-opacity must lie in [0, 1]");
            scene.skipOpacity = *args->skipOpacity;
        }
        if (args->noPreintegration) scene.preintegration = false;
        if (args->jitter) scene.jitter = true;
        if (args->noJitter) scene.jitter = false;
        if (args->silhouetteRefine) {
            if (!(*args->silhouetteRefine >= 1 && *args->silhouetteRefine <= 16))
                throw plume::Error("--silhouette-refine must lie in [1, 16]");
            scene.silhouetteRefine = *args->silhouetteRefine;
        }
        if (args->moving) scene = render::whileMoving(scene);
        if (args->arrows) scene.arrows.enabled = true;
        if (args->ao) scene.ambientOcclusion.enabled = true;
        if (args->reference) scene.densityReference = *args->reference;
        args->particles.apply(scene);
        const auto [width, height] = parseSize(args->size);

        std::optional<ingest::Query> query;  // parsed first: a bad query fails before any work
        if (!args->query.empty()) query = parseQueryFlag(args->query);
        const ingest::BakePlanOptions planOptions = args->bake.planOptions();
        const std::string file = args->bake.inputPath(args->file, args->demo);
        cache::Workspace ws(args->bake.workspace(file, args->dataset.options()));
        const ingest::Dataset& ds = ws.dataset();
        // A movie without a range plays every step.
        const std::string rangeText = !args->steps.empty() ? args->steps : (movie && !args->step) ? std::string("0:") : "";
        // The step a scene file was saved at, unless --step / --steps say otherwise.
        const std::size_t oneStep = args->step.value_or(scene.step.value_or(0));
        const StepRange range = rangeText.empty()
                                    ? parseStepRange(std::to_string(oneStep), ds.stepCount(), args->step ? "--step" : "the scene's step")
                                    : parseStepRange(rangeText, ds.stepCount());
        const bool many = !rangeText.empty() || movie;
        // One PNG named for a range would silently become a folder of that name.
        if (many && !args->out.empty() && std::filesystem::path(args->out).extension() == ".png")
            throw plume::UsageError("-o " + args->out + " names a PNG, but --steps " + args->steps +
                                    " makes one picture per step: give a folder (-o DIR), or --step N for one picture");
        args->camera.apply(scene, ds, !args->scene.empty());
        // The frames of a movie go to -o DIR when given, else to a new hidden folder beside the
        // movie, removed afterwards.
        const std::filesystem::path movieFile = args->movie;
        const std::filesystem::path movieFolder = movieFile.has_parent_path() ? movieFile.parent_path() : std::filesystem::path(".");
        const bool temporaryFrames = args->out.empty();
        std::filesystem::path framesDir = args->out;

        // Every output against the inputs (each series member, the cache folder) and for a folder
        // that accepts it, before any work (issue 12): the scene is written and the bake starts
        // only after this. A frames folder may be the series' own folder; no frame may be a member.
        // The --scene file is an input too, except that --save-scene may update it.
        std::vector<std::string> inputs = ds.files();
        const OutputGuard sceneGuard(inputs, args->bake.cacheRoot());
        if (!args->scene.empty()) inputs.push_back(args->scene);
        const OutputGuard guard(inputs, args->bake.cacheRoot());
        if (!many) guard.checkFile({"-o", "the PNG", args->out});
        if (many && !temporaryFrames) {
            guard.checkFolder({"-o", "the frames folder", framesDir});
            for (std::size_t i = range.first; i <= range.last; ++i)
                guard.checkFile({"-o", "the frame", framesDir / frameName(i)}, false);
        }
        if (movie) {  // its folder is made when missing
            guard.checkFile({"--movie", "the movie", movieFile}, false);
            guard.checkFolder({"--movie", "the movie's folder", movieFolder});
        }
        if (!args->saveScene.empty()) sceneGuard.checkFile({"--save-scene", "the scene file", args->saveScene});
        {
            std::vector<Output> named;
            if (!args->out.empty()) named.push_back({"-o", many ? "the frames folder" : "the PNG", args->out});
            if (movie) named.push_back({"--movie", "the movie", movieFile});
            if (!args->saveScene.empty()) named.push_back({"--save-scene", "the scene file", args->saveScene});
            OutputGuard::refuseCollisions(named);
        }

        if (!args->saveScene.empty()) render::saveScene(scene, args->saveScene);
        if (many && temporaryFrames) {
            std::error_code ec;
            std::filesystem::create_directories(movieFolder, ec);
            if (ec) throw plume::Error("cannot write the movie " + movieFile.string() + " (--movie): " + ec.message());
            std::string dir = (movieFolder / ("." + movieFile.filename().string() + ".frames-XXXXXX")).string();
            if (!::mkdtemp(dir.data()))
                throw plume::Error("cannot make a folder for the frames beside the movie " + movieFile.string() +
                                   ": " + std::strerror(errno));
            framesDir = dir;
        } else if (many) {
            std::error_code ec;
            std::filesystem::create_directories(framesDir, ec);
            if (ec) throw plume::Error("cannot write the frames folder " + framesDir.string() + " (-o): " + ec.message());
        }
        struct RemoveTemporary {  // also when a bake or the encoder fails
            std::filesystem::path dir;
            ~RemoveTemporary() {
                std::error_code ec;
                if (!dir.empty()) std::filesystem::remove_all(dir, ec);
            }
        } removeFrames{many && temporaryFrames ? framesDir : std::filesystem::path()};
        std::vector<std::filesystem::path> frames;

        const ingest::BakePlan& plan = ws.plan(planOptions);
        // One camera for every picture: fitted to the robust extent of the range (or its first step).
        args->camera.frameScene(scene, ds, range, 0.5 * plan.radius);
        cache::DiskCache& disk = ws.disk();
        // Only what the scene calls for: a density only in volume mode, a gradient only when it
        // shades or draws silhouettes, the particles (and just their drawn attributes) only in
        // the particle modes.
        cache::ProductRequest products = render::productsFor(scene, plan);
        products.arrows.reset();  // drawn and reported step by step below (printArrows)
        if (query && !products.particles) products.particles = cache::ParticleRequest{};  // volume mode: positions for the markers
        // One picture: its cache entry is written after the PNG (time to the first picture).
        cache::StepBaker baker = ws.baker(products, false, !many);
        for (const std::string& w : ws.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
        // Trajectory arrows (issue 7) only when the scene turns them on: none read, matched or
        // clustered otherwise. Cached beside the .vdb files per window and thresholds.
        std::optional<cache::ArrowBaker> arrowBaker;
        if (scene.arrows.enabled) arrowBaker.emplace(ds, plan, render::arrowParams(scene.arrows, plan.radius), &disk);

        // Bake (or load) every step first: one normalisation for the whole range, so colours
        // do not jump between the pictures of a sequence.
        std::vector<cache::BakedStep> steps;
        std::optional<cache::StepStore> pendingStore;  // of the one step, when deferred
        std::vector<double> bakeSeconds;
        double seen = 0;
        for (std::size_t i = range.first; i <= range.last; ++i) {
            const auto tb = Clock::now();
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
        if (scene.densityReference) reference = *scene.densityReference, refFrom = "the scene";
        else if (const auto all = ws.allStepsMax()) reference = *all, refFrom = "all steps";

        render::HeadlessFrameRenderer gpu;
        for (const ingest::AttributeInfo& a : ds.attributes())
            if (a.name == scene.particles.colourAttribute && a.components > 1) gpu.renderer().setColourIsVector(true);
        std::unique_ptr<render::ArrowRenderer> arrowsGl;
        std::size_t arrowFailures = 0;
        const render::ArrowStyle arrowStyle = render::arrowStyle(scene.arrows, plan.radius);
        if (arrowBaker) {
            arrowsGl = std::make_unique<render::ArrowRenderer>();
            gpu.renderer().addGeometryPass([&](const render::Scene&, const render::ViewSetup& v, int, int) {
                arrowsGl->draw(v, arrowStyle);
            });
        }
        std::printf("plume render: %s, steps %zu..%zu at %dx%d on %s\n", file.c_str(), range.first, range.last, width,
                    height, gpu.device().c_str());
        if (!scene.needsDensity()) {
            const auto& p = scene.particles;
            std::printf("  mode     %s, colour %s, radius %s%s, shading %s, depth silhouettes %s\n",
                        render::renderModeName(scene.mode), p.colourAttribute.empty() ? "(uniform)" : p.colourAttribute.c_str(),
                        p.radiusAttribute.empty() ? (p.radius > 0 ? std::to_string(p.radius).c_str() : "auto") : p.radiusAttribute.c_str(),
                        p.tensorAttribute.empty() ? "" : (", ellipsoids from " + p.tensorAttribute).c_str(),
                        render::shadingName(p.shading), scene.depthSilhouettes.enabled ? "on" : "off");
        } else
        std::printf("  scene    %s, shading %s, silhouettes %s, emphasis [%g, %g] alpha %g/%g, ray step %g voxels\n",
                    scene.colourMap.c_str(), render::shadingName(scene.shading), scene.silhouettes ? "on" : "off",
                    scene.emphasis.rhoMin, scene.emphasis.rhoMax, scene.emphasis.alpha1, scene.emphasis.alpha2, scene.rayStep);
        if (scene.needsDensity())
            std::printf("  density  normalised by %.6g (max over %s)%s\n", reference, refFrom.c_str(),
                        scene.needsGradient() ? ", gradient baked" : ", no gradient (not needed)");
        else
            std::printf("  density  not baked (not needed in %s mode)\n", render::renderModeName(scene.mode));
        if (const auto& ao = products.occlusion)
            std::printf("  ambient occlusion  %d directions, distance %.4g, strength %g, from %s\n", ao->samples,
                        ao->distance, scene.ambientOcclusion.strength,
                        scene.needsDensity() ? "the step's density (AO voxel 2h)" : "a density baked for it alone (voxel 2h)");
        for (std::size_t i = range.first; i <= range.last; ++i) {
            cache::BakedStep& s = steps[i - range.first];
            if (many) s = baker.get(i).step;
            gpu.renderer().upload(s);
            if (query) {
                std::size_t n = 0;
                gpu.renderer().setHighlight(queryMask(ds, i, *query, &n));
                std::printf("  step %zu: query '%s' highlights %zu particles\n", i, query->text().c_str(), n);
            }
            if (arrowBaker && !printArrows(i, *arrowBaker, *arrowsGl, arrowStyle)) arrowFailures++;
            render::Image img = gpu.renderer().render(scene, width, height, reference);
            drawOverlays(img, gpu.renderer(), scene, render::timeLabel(s.meta.time, i, range.first, range.last));
            const std::filesystem::path out = many ? framesDir / frameName(i) : std::filesystem::path(args->out);
            render::writePng(img, out);
            frames.push_back(out);
            const auto& st = gpu.renderer().stats();
            std::printf("  step %zu: %s %.3f s, upload %.3f s (%zu bricks, %zu particles, %.1f MiB), render %.3f s -> %s\n", i,
                        scene.needsDensity() ? "bake/load" : "read", bakeSeconds[i - range.first], st.uploadSeconds,
                        gpu.renderer().volume().stats().bricks, gpu.renderer().particles().count(),
                        double(st.gpuBytes) / 1048576.0, st.frameSeconds, out.string().c_str());
            if (pendingStore) {
                const auto ts = Clock::now();
                std::vector<std::string> storeWarnings;
                const std::size_t bytes = baker.store(s, *pendingStore, &storeWarnings);
                for (const std::string& w : storeWarnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
                std::printf("  step %zu: stored in the disk cache after the picture (%.1f MiB, %.3f s)\n", i,
                            double(bytes) / 1048576.0, since(ts));
                pendingStore.reset();
            }
            if (many) s = {};
        }
        if (movie) {
            const auto tm = Clock::now();
            encodeMovie(frames, movieFile, args->movieFps, args->ffmpeg);
            std::printf("  movie    %zu frames at %g fps -> %s (%.2f s)\n", frames.size(), args->movieFps,
                        movieFile.string().c_str(), since(tm));
        }
        std::printf("done in %.2f s\n", since(t0));
        exitCode = arrowFailures ? 1 : 0;  // as plume bake: the other pictures are written
    });
}

}  // namespace plume::cli
