// SPDX-License-Identifier: MIT
// plume view: the interactive viewer on a file or a demo, playing through the streaming cache.
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>

#include "BakeFlags.h"
#include "CameraFlags.h"
#include "Commands.h"
#include "InfoQuery.h"
#include "OutputGuard.h"
#include "ParticleFlags.h"
#include "StepRange.h"
#include "plume/Error.h"
#include "plume/cache/DensityReference.h"
#include "plume/cache/Arrows.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/ingest/Query.h"
#include "plume/render/Products.h"
#include "plume/render/Viewer.h"

namespace plume::cli {

void addViewCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::string file, demo, scene, steps, memory = "1GiB", screenshot, saveScene = "plume-scene.json", query;
        double fps = 10;
        std::size_t frames = 0;
        bool play = false, loop = true, arrows = false;
        DatasetFlags dataset;
        BakeFlags bake;
        ParticleFlags particles;
        CameraFlags camera;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("view", "Open the interactive viewer (GLFW + ImGui) on a sequence");
    cmd->add_option("FILE", args->file, "Particle file (or folder / pattern of a series)");
    cmd->add_option("--demo", args->demo, "View a built-in demo (karman, jet, dambreak) instead of a file");
    cmd->add_option("--scene", args->scene, "Scene file to start from (docs/SCENE.md)");
    cmd->add_option("--steps", args->steps, "Range a:b to play (default: all)");
    cmd->add_option("--memory", args->memory, "Memory budget of the streaming cache")->capture_default_str();
    cmd->add_option("--fps", args->fps, "Playback rate, steps per second")->capture_default_str();
    cmd->add_flag("--play", args->play, "Start playing");
    cmd->add_flag("--arrows", args->arrows, "Start with trajectory arrows on (scene key arrows)");
    cmd->add_option("--query", args->query, "Start with this query in the find-particles box (docs/CLI.md grammar)");
    cmd->add_option("--frames", args->frames, "Close after this many frames (scripts, tests)");
    cmd->add_option("--screenshot", args->screenshot, "PNG the Screenshot button (and --frames) writes");
    CLI::Option* saveScene =
        cmd->add_option("--save-scene", args->saveScene, "Where the Save scene button writes")->capture_default_str();
    args->dataset.add(*cmd);
    args->bake.add(*cmd);
    args->particles.add(*cmd);
    args->camera.add(*cmd);

    cmd->callback([args, saveScene, &exitCode] {
        const std::string file = args->bake.inputPath(args->file, args->demo);
        render::ViewerOptions vo;
        vo.scene = args->scene.empty() ? render::Scene{} : render::loadScene(args->scene);
        // The viewer starts with the time label and the triad (a scene file says for itself).
        if (args->scene.empty()) vo.scene.overlays.timeLabel = vo.scene.overlays.axes = true;
        args->particles.apply(vo.scene);
        if (args->arrows) vo.scene.arrows.enabled = true;
        vo.title = "Plume: " + file;
        vo.play = args->play;
        vo.startStep = vo.scene.step;
        vo.exitAfterFrames = args->frames;
        vo.screenshot = args->screenshot;
        if (!args->query.empty()) vo.initialQuery = parseQueryFlag(args->query).text();  // a bad one fails here
        vo.sceneFile = args->saveScene;
        // The gradient is baked when the starting scene needs it; shading switched on later uses
        // central differences, so toggling an effect never rebakes anything.
        vo.gradientBaked = vo.scene.needsGradient();

        cache::StepCacheOptions co;
        co.memoryBudget = byteSizeFlag("--memory", args->memory);
        if (co.memoryBudget == 0) throw plume::Error("--memory must be more than 0 bytes");
        const ingest::BakePlanOptions planOptions = args->bake.planOptions(co.memoryBudget);
        const ingest::Dataset ds = ingest::Dataset::open(file, args->dataset.options());
        const StepRange range = parseStepRange(args->steps, ds.stepCount());
        args->camera.apply(vo.scene, ds, !args->scene.empty());
        // The screenshot and the scene never overwrite an input (issue 12); named outputs must be
        // writable before the window opens (the --frames screenshot is written on the way out);
        // the defaults are only checked against the inputs: a button that cannot write says so
        // in the viewer. The --scene file may be updated by Save scene, not by Screenshot.
        std::vector<std::string> inputs = ds.files();
        const OutputGuard sceneGuard(inputs, args->bake.cacheRoot());
        if (!args->scene.empty()) inputs.push_back(args->scene);
        const OutputGuard guard(inputs, args->bake.cacheRoot());
        if (!args->screenshot.empty()) guard.checkFile({"--screenshot", "the screenshot", args->screenshot});
        else guard.refuseInputs({"--screenshot (default)", "the screenshot", render::defaultScreenshot});
        if (saveScene->count()) sceneGuard.checkFile({"--save-scene", "the scene file", args->saveScene});
        else sceneGuard.refuseInputs({"--save-scene (default)", "the scene file", args->saveScene});
        OutputGuard::refuseCollisions({{"--screenshot", "the screenshot", args->screenshot.empty() ? std::filesystem::path(render::defaultScreenshot) : std::filesystem::path(args->screenshot)},
                                       {"--save-scene", "the scene file", args->saveScene}});
        ingest::requireReadableStep(ds);  // else "no step has particles" hides why
        const ingest::BakePlan plan = ingest::planBake(ds, planOptions);
        for (const std::string& w : plan.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        // One camera for the whole range, fitted to the data's robust extent (issue 19).
        args->camera.frameScene(vo.scene, ds, range, 0.5 * plan.radius);
        cache::DiskCache disk(args->bake.cacheRoot());
        co.ioThreads = 2;
        // Only what the scene draws: the density in volume mode, the particles and their drawn
        // attributes in the particle modes. A switch in the viewer makes a new source and cache.
        struct Pipeline {
            std::unique_ptr<cache::StepBakerSource> source;
            std::unique_ptr<cache::StepCache> steps;
        } pipe;
        auto open = [&](const render::Scene& sc) {
            cache::StepBakerOptions bo = render::bakerOptions(sc, plan, args->bake.backendChoice());
            bo.gradient = vo.gradientBaked;  // the starting scene's: shading turned on later uses central differences
            // The starting scene's arrows are a product of each step (prefetched with it).
            if (sc.arrows.enabled) bo.arrows = render::arrowParams(sc.arrows, plan.radius);
            // Started with a query in volume mode: the positions too, for the highlight markers.
            if (!vo.initialQuery.empty() && !bo.particles) bo.particles = cache::ParticleRequest{};
            std::optional<cache::Playback> pb;
            if (pipe.steps) pb = pipe.steps->playback();
            pipe.steps.reset();  // joins its threads before its source goes
            pipe.source = std::make_unique<cache::StepBakerSource>(ds, plan, bo, &disk);
            pipe.steps = std::make_unique<cache::StepCache>(*pipe.source, co);
            if (pb) pipe.steps->setPlayback(*pb);
            return std::ref(*pipe.steps);
        };
        cache::StepCache& steps = open(vo.scene);
        cache::Playback pb;
        pb.order = {range.first, range.last, args->loop, false};
        pb.stepsPerSecond = args->fps;
        steps.setPlayback(pb);
        vo.reopen = [&](const render::Scene& sc) -> cache::StepCache& { return open(sc); };
        for (const ingest::AttributeInfo& a : ds.attributes()) {
            vo.attributes.push_back(a.name);
            for (int c = 0; a.components > 1 && c < a.components; ++c) vo.attributes.push_back(a.name + "[" + std::to_string(c) + "]");
        }
        cache::DensityReference reference;
        if (vo.scene.densityReference) reference.setUser(vo.scene.densityReference);
        else if (const auto all = disk.index(ds.source(), pipe.source->baker().params()).allStepsMax()) reference.setAllSteps(*all);
        // Arrows switched on (or re-tuned) in the viewer: computed on the viewer's worker from a
        // dataset of their own (a Dataset is for one thread at a time), cached on disk like the
        // streaming cache's.
        struct ArrowSide {
            ingest::Dataset ds;
            std::unique_ptr<cache::ArrowBaker> baker;
        };
        auto side = std::make_shared<ArrowSide>(ArrowSide{ingest::Dataset::open(file, args->dataset.options()), nullptr});
        vo.kernelRadius = plan.radius;
        vo.arrows = [side, plan, &disk](std::size_t step, const cache::ArrowParams& params) {
            if (!side->baker || !(side->baker->params() == params))
                side->baker = std::make_unique<cache::ArrowBaker>(side->ds, plan, params, &disk);
            return side->baker->get(step);
        };
        // The query box: the shown step read with every attribute from a dataset of its own, on
        // the viewer's query worker (one call at a time).
        auto querySide = std::make_shared<ingest::Dataset>(ingest::Dataset::open(file, args->dataset.options()));
        vo.query = [querySide](std::size_t step, const std::string& text) {
            const ingest::Query q = ingest::Query::parse(text);
            const ingest::ParticleStep s = querySide->readStep(step, {.ids = true, .allAttributes = true});
            const auto kept = q.evaluate(s), dropped = q.evaluateDropped(s);
            render::QueryMatches m;
            m.step = step, m.particles = s.count(), m.matches = kept.size(), m.droppedMatches = dropped.size();
            m.mask = ingest::highlightMask(s.count(), kept);
            for (const std::size_t d : dropped)
                if (m.rows.size() < 500) m.rows.push_back(matchText(s, d, true));
            for (const std::size_t k : kept)
                if (m.rows.size() < 500) m.rows.push_back(matchText(s, k, false));
            return m;
        };
        render::runViewer(steps, reference, vo);
        exitCode = 0;
    });
}

}  // namespace plume::cli
