// SPDX-License-Identifier: MIT
// plume view: the interactive viewer on a file or a demo, playing through the streaming cache.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "BakeFlags.h"
#include "CameraFlags.h"
#include "Commands.h"
#include "InfoQuery.h"
#include "OutputGuard.h"
#include "PreviewFlags.h"
#include "SceneFlags.h"
#include "StepRange.h"
#include "plume/Error.h"
#include "plume/cache/Arrows.h"
#include "plume/cache/DensityReference.h"
#include "plume/cache/Preview.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/cache/Workspace.h"
#include "plume/ingest/Query.h"
#include "plume/render/Products.h"
#include "plume/render/Viewer.h"

namespace plume::cli {

namespace {

struct ViewArgs {
    std::string file, demo, scene, steps, memory = "1GiB", gpuMemory = "512MiB", screenshot,
                                          saveScene = "plume-scene.json", query;
    double fps = 10;
    std::size_t frames = 0;
    bool play = false, loop = true, noPreview = false, firstPictureTimes = false;
    PreviewFlags preview;
    DatasetFlags dataset;
    BakeFlags bake;
    VolumeFlags volume;
    ParticleFlags particles;
    CameraFlags camera;
};

/// The flags; returns --save-scene's option (whether it was given decides how it is checked).
CLI::Option* addViewFlags(CLI::App& cmd, ViewArgs& a) {
    cmd.add_option("FILE", a.file, "Particle file (or folder / pattern of a series)");
    cmd.add_option("--demo", a.demo,
                   "View a built-in demo (karman, jet, dambreak) instead of a file");
    cmd.add_option("--scene", a.scene, "Scene file to start from (docs/SCENE.md)");
    cmd.add_option("--steps", a.steps, "Range a:b to play (default: all)");
    cmd.add_option("--memory", a.memory, "Memory budget of the streaming cache")
        ->capture_default_str();
    cmd.add_option("--gpu-memory", a.gpuMemory,
                   "GPU budget of uploaded volumes: steps shown again while resident are not "
                   "uploaded again (on llvmpipe this is process memory); 0 = one step only")
        ->capture_default_str();
    cmd.add_option("--fps", a.fps, "Playback rate, steps per second")->capture_default_str();
    cmd.add_flag("--play", a.play, "Start playing");
    cmd.add_option("--query", a.query,
                   "Start with this query in the find-particles box (docs/CLI.md grammar)");
    cmd.add_option("--frames", a.frames, "Close after this many frames (scripts, tests)");
    cmd.add_option("--screenshot", a.screenshot, "PNG the Screenshot button (and --frames) writes");
    cmd.add_flag("--no-preview", a.noPreview,
                 "Show nothing of an unbaked step until its exact bake (no preview first)");
    a.preview.add(cmd);
    cmd.add_flag("--first-picture-times", a.firstPictureTimes,
                 "Print when the window, the first frame, the preview and the exact step were "
                 "drawn, then close (a harness)");
    CLI::Option* saveScene =
        cmd.add_option("--save-scene", a.saveScene, "Where the Save scene button writes")
            ->capture_default_str();
    a.dataset.add(cmd);
    a.bake.add(cmd);
    a.volume.add(cmd);  // every scene flag of plume render
    a.particles.add(cmd);
    a.camera.add(cmd);
    return saveScene;
}

/// The screenshot and the scene never overwrite an input (issue 12); named outputs must be
/// writable before the window opens (the --frames screenshot is written on the way out); the
/// defaults are only checked against the inputs: a button that cannot write says so in the
/// viewer. The --scene file may be updated by Save scene, not by Screenshot.
void checkViewOutputs(const ViewArgs& a, const ingest::Dataset& ds, bool saveSceneGiven) {
    std::vector<std::string> inputs = ds.files();
    const OutputGuard sceneGuard(inputs, a.bake.cacheRoot());
    if (!a.scene.empty()) inputs.push_back(a.scene);
    const OutputGuard guard(inputs, a.bake.cacheRoot());
    if (!a.screenshot.empty())
        guard.checkFile({"--screenshot", "the screenshot", a.screenshot});
    else
        guard.refuseInputs({"--screenshot (default)", "the screenshot", render::defaultScreenshot});
    if (saveSceneGiven)
        sceneGuard.checkFile({"--save-scene", "the scene file", a.saveScene});
    else
        sceneGuard.refuseInputs({"--save-scene (default)", "the scene file", a.saveScene});
    OutputGuard::refuseCollisions(
        {{"--screenshot", "the screenshot",
          a.screenshot.empty() ? std::filesystem::path(render::defaultScreenshot)
                               : std::filesystem::path(a.screenshot)},
         {"--save-scene", "the scene file", a.saveScene}});
}

/// The query box: the shown step read with every attribute, on the viewer's query worker.
std::function<render::QueryMatches(std::size_t, const std::string&)> queryProvider(
    const ingest::Dataset& ds) {
    return [&ds](std::size_t step, const std::string& text) {
        const ingest::Query q = ingest::Query::parse(text);
        const ingest::ParticleStep s = ds.readStep(step, {.ids = true, .allAttributes = true});
        const auto kept = q.evaluate(s), dropped = q.evaluateDropped(s);
        render::QueryMatches m;
        m.step = step, m.particles = s.count(), m.matches = kept.size(),
        m.droppedMatches = dropped.size();
        m.mask = ingest::highlightMask(s.count(), kept);
        for (const std::size_t d : dropped)
            if (m.rows.size() < 500) m.rows.push_back(matchText(s, d, true));
        for (const std::size_t k : kept)
            if (m.rows.size() < 500) m.rows.push_back(matchText(s, k, false));
        return m;
    };
}

/// The viewer's previews: for a step whose exact density is not on disk (in the form the
/// viewer loads), made by `baker` on the viewer's worker.
render::PreviewProvider previewProvider(cache::Workspace& ws,
                                        std::shared_ptr<const cache::PreviewBaker> baker,
                                        std::optional<cache::TexelFormat> bricks) {
    return [&ws, baker, bricks](std::size_t step) -> std::optional<cache::BakedStep> {
        const ingest::SourceIdentity source = ws.dataset().source();
        std::error_code ec;
        const bool exact =
            bricks ? std::filesystem::is_regular_file(
                         ws.disk().bricksPath(source, ws.params(), step, *bricks), ec)
                   : ws.disk().contains(source, ws.params(), step, cache::Product::Density);
        if (exact) return std::nullopt;
        cache::PreviewOutcome p = baker->get(step);
        for (const std::string& w : p.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        return std::move(p.step);
    };
}

void runView(const ViewArgs& a, bool saveSceneGiven, int& exitCode) {
    const auto started = std::chrono::steady_clock::now();
    const std::string file = a.bake.inputPath(a.file, a.demo);
    render::ViewerOptions vo;
    vo.scene = a.scene.empty() ? render::Scene{} : render::loadScene(a.scene);
    // The viewer starts with the time label and the triad (a scene file says for itself).
    if (a.scene.empty()) vo.scene.overlays.timeLabel = vo.scene.overlays.axes = true;
    a.volume.apply(vo.scene);
    a.particles.apply(vo.scene);
    vo.title = "Plume: " + file;
    vo.play = a.play;
    vo.startStep = vo.scene.step;
    vo.exitAfterFrames = a.frames;
    vo.screenshot = a.screenshot;
    if (!a.query.empty()) vo.initialQuery = parseQueryFlag(a.query).text();  // a bad one fails here
    vo.sceneFile = a.saveScene;
    // The gradient is baked when the starting scene needs it; shading switched on later uses
    // central differences, so toggling an effect never rebakes anything.
    vo.gradientBaked = vo.scene.needsGradient() && !a.bake.bricks();

    cache::StepCacheOptions co;
    co.memoryBudget = byteSizeFlag("--memory", a.memory);
    if (co.memoryBudget == 0) throw plume::Error("--memory must be more than 0 bytes");
    vo.gpuMemoryBudget = byteSizeFlag("--gpu-memory", a.gpuMemory);
    const ingest::BakePlanOptions planOptions = a.bake.planOptions(co.memoryBudget);
    cache::Workspace ws(a.bake.workspace(file, a.dataset.options(), double(co.memoryBudget)));
    const ingest::Dataset& ds = ws.dataset();
    const StepRange range = parseStepRange(a.steps, ds.stepCount());
    a.camera.apply(vo.scene, ds, !a.scene.empty());
    checkViewOutputs(a, ds, saveSceneGiven);
    const ingest::BakePlan& plan = ws.plan(planOptions);
    printWarnings(ws.warnings());
    // One camera for the whole range, fitted to the data's robust extent (issue 19).
    a.camera.frameScene(vo.scene, ds, range, 0.5 * plan.radius);
    co.ioThreads = 2;
    // Only what the scene draws: the density in volume mode, the particles and their drawn
    // attributes in the particle modes. A switch in the viewer makes a new source and cache.
    struct Pipeline {
        std::unique_ptr<cache::StepBakerSource> source;
        std::unique_ptr<cache::StepCache> steps;
    } pipe;
    // What the viewer's scene asks of each step. Shading switched on later uses central
    // differences, and arrows switched on later are computed on the viewer's worker, so
    // neither reopens the cache: only the starting scene's gradient and arrows are products.
    const std::optional<cache::ArrowParams> startArrows =
        vo.scene.arrows.enabled ? std::optional(render::arrowParams(vo.scene.arrows, plan.radius))
                                : std::nullopt;
    vo.products = [&plan, startArrows, gradient = vo.gradientBaked, bricks = a.bake.bricks(),
                   query = !vo.initialQuery.empty()](const render::Scene& sc) {
        cache::ProductRequest r = render::productsFor(sc, plan, bricks);
        r.gradient = gradient && r.density;
        r.arrows = startArrows;
        // Started with a query in volume mode: the positions too, for the highlight markers.
        if (query && !r.particles) r.particles = cache::ParticleRequest{};
        return r;
    };
    auto open = [&](const render::Scene& sc) {
        std::optional<cache::Playback> pb;
        if (pipe.steps) pb = pipe.steps->playback();
        pipe.steps.reset();  // joins its threads before its source goes
        pipe.source = ws.source(vo.products(sc));
        pipe.steps = std::make_unique<cache::StepCache>(*pipe.source, co);
        if (pb) pipe.steps->setPlayback(*pb);
        return std::ref(*pipe.steps);
    };
    cache::StepCache& steps = open(vo.scene);
    cache::Playback pb;
    pb.order = {range.first, range.last, a.loop, false};
    pb.stepsPerSecond = a.fps;
    steps.setPlayback(pb);
    vo.reopen = [&](const render::Scene& sc) -> cache::StepCache& { return open(sc); };
    for (const ingest::AttributeInfo& attr : ds.attributes()) {
        vo.attributes.push_back(attr.name);
        for (int c = 0; attr.components > 1 && c < attr.components; ++c)
            vo.attributes.push_back(attr.name + "[" + std::to_string(c) + "]");
    }
    cache::DensityReference reference;
    if (vo.scene.densityReference)
        reference.setUser(vo.scene.densityReference);
    else if (const auto all = ws.allStepsMax())
        reference.setAllSteps(*all);
    // Arrows switched on (or re-tuned) in the viewer: computed on the viewer's worker (the
    // workspace's dataset serialises its reads), cached on disk like the streaming cache's.
    auto arrowBaker = std::make_shared<std::unique_ptr<cache::ArrowBaker>>();
    vo.kernelRadius = plan.radius;
    vo.arrows = [arrowBaker, &ws](std::size_t step, const cache::ArrowParams& params) {
        std::unique_ptr<cache::ArrowBaker>& b = *arrowBaker;
        if (!b || !(b->params() == params))
            b = std::make_unique<cache::ArrowBaker>(ws.dataset(), ws.plan(), params, &ws.disk());
        return b->get(step);
    };
    vo.query = queryProvider(ds);
    if (!a.noPreview) {
        auto baker = std::make_shared<const cache::PreviewBaker>(ds, plan, a.preview.params(),
                                                                 &ws.disk(), ws.backend());
        vo.preview = previewProvider(ws, baker, a.bake.bricks());
        const cache::PreviewParams& p = baker->params();
        vo.previewLabel = "PREVIEW (" +
                          (p.stride ? p.describe()
                                    : "a subsample, voxel " + std::to_string(p.voxelFactor) + "h") +
                          "): the exact bake follows";
    }
    vo.firstPictureTimes = a.firstPictureTimes;
    vo.started = started;
    render::runViewer(steps, reference, vo);
    exitCode = 0;
}

}  // namespace

void addViewCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<ViewArgs>();
    CLI::App* cmd =
        app.add_subcommand("view", "Open the interactive viewer (GLFW + ImGui) on a sequence");
    CLI::Option* saveScene = addViewFlags(*cmd, *args);
    cmd->callback(
        [args, saveScene, &exitCode] { runView(*args, saveScene->count() > 0, exitCode); });
}

}  // namespace plume::cli
