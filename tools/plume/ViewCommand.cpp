// SPDX-License-Identifier: MIT
// plume view: the interactive viewer on a file or a demo, playing through the streaming cache.
#include <cstdio>

#include "BakeFlags.h"
#include "Commands.h"
#include "StepRange.h"
#include "plume/Error.h"
#include "plume/cache/DensityReference.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/render/Viewer.h"

namespace plume::cli {

void addViewCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::string file, demo, scene, steps, memory = "1GiB", screenshot, saveScene = "plume-scene.json";
        double fps = 10;
        std::size_t frames = 0;
        bool play = false, loop = true;
        DatasetFlags dataset;
        BakeFlags bake;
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
    cmd->add_option("--frames", args->frames, "Close after this many frames (scripts, tests)");
    cmd->add_option("--screenshot", args->screenshot, "PNG the Screenshot button (and --frames) writes");
    cmd->add_option("--save-scene", args->saveScene, "Where the Save scene button writes")->capture_default_str();
    args->dataset.add(*cmd);
    args->bake.add(*cmd);

    cmd->callback([args, &exitCode] {
        const std::string file = args->bake.inputPath(args->file, args->demo);
        render::ViewerOptions vo;
        vo.scene = args->scene.empty() ? render::Scene{} : render::loadScene(args->scene);
        vo.title = "Plume: " + file;
        vo.play = args->play;
        vo.exitAfterFrames = args->frames;
        vo.screenshot = args->screenshot;
        vo.sceneFile = args->saveScene;
        // The gradient is baked when the starting scene needs it; shading switched on later uses
        // central differences, so toggling an effect never rebakes anything.
        vo.gradientBaked = vo.scene.needsGradient();

        const ingest::Dataset ds = ingest::Dataset::open(file, args->dataset.options());
        const StepRange range = parseStepRange(args->steps, ds.stepCount());
        const ingest::BakePlan plan = ingest::planBake(ds, args->bake.planOptions());
        for (const std::string& w : plan.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        cache::DiskCache disk(args->bake.cacheRoot());
        cache::StepBakerSource source(ds, plan, {vo.gradientBaked, args->bake.backendChoice(), false}, &disk);
        cache::StepCacheOptions co;
        co.memoryBudget = ingest::parseByteSize(args->memory);
        if (co.memoryBudget == 0) throw plume::Error("--memory must be more than 0 bytes");
        co.ioThreads = 2;
        cache::StepCache steps(source, co);
        cache::Playback pb;
        pb.order = {range.first, range.last, args->loop, false};
        pb.stepsPerSecond = args->fps;
        steps.setPlayback(pb);
        cache::DensityReference reference;
        if (vo.scene.densityReference) reference.setUser(vo.scene.densityReference);
        else if (const auto all = disk.index(ds.source(), source.baker().params()).allStepsMax()) reference.setAllSteps(*all);
        render::runViewer(steps, reference, vo);
        exitCode = 0;
    });
}

}  // namespace plume::cli
