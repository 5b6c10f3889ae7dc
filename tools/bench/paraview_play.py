# SPDX-License-Identifier: MIT
# The ParaView 5.11 side of the playback comparison (issue 5), run by tools/bench/bench_paraview.sh
# under pvbatch + Xvfb: the H5Part reader, GaussianResampling to a cube grid at the same kernel
# radius as Plume's bake, and a volume render per step, for the first few steps. Prints one JSON
# line per step (seconds for read + resample, render, and the process's RSS after the step) and a
# summary line. Usage: pvbatch paraview_play.py FILE RADIUS STEPS GRID OUT_PNG_PREFIX
import json
import resource
import sys
import time

from paraview.simple import (ColorBy, GaussianResampling, GetActiveViewOrCreate, GetAnimationScene,
                             GetSettingsProxy, H5PartReader, Render, SaveScreenshot, Show)


def rss_mib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def main():
    path, radius, steps, grid, prefix = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
    # The geometry cache for animation (on by default in 5.11) is what makes replays fast in
    # ParaView, and the cache that grows with every step played; left as a user has it.
    GetSettingsProxy("GeneralSettings").CacheGeometryForAnimation = 1

    t0 = time.perf_counter()
    reader = H5PartReader(FileName=path)
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if hasattr(reader.TimestepValues, "__len__") else [reader.TimestepValues]
    open_s = time.perf_counter() - t0

    reader.UpdatePipeline(times[0])
    b = reader.GetDataInformation().GetBounds()
    diagonal = ((b[1] - b[0]) ** 2 + (b[3] - b[2]) ** 2 + (b[5] - b[4]) ** 2) ** 0.5
    splat = GaussianResampling(Input=reader)
    splat.ResampleField = ["POINTS", "ignore arrays"]  # density: every particle weighs 1
    splat.ResamplingGrid = [grid, grid, grid]
    splat.GaussianSplatRadius = radius / diagonal  # a fraction of the sampled box's diagonal
    splat.SplatAccumulationMode = "Sum"  # a kernel density estimate sums the kernels
    splat.ScaleSplats = 0
    splat.EllipticalSplats = 0

    # The first step's resampling, timed here: Show() below would run it untimed.
    first_resample = time.perf_counter()
    splat.UpdatePipeline(times[0])
    first_resample = time.perf_counter() - first_resample

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [512, 512]
    display = Show(splat, view)
    display.SetRepresentationType("Volume")
    ColorBy(display, ("POINTS", "SplatterValues"))
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()

    results = []
    for i, t in enumerate(times[:steps]):
        s0 = time.perf_counter()
        scene.AnimationTime = t
        splat.UpdatePipeline(t)
        s1 = time.perf_counter()
        view.ViewTime = t
        Render(view)
        s2 = time.perf_counter()
        if i == 0:
            SaveScreenshot(prefix + "-step0.png", view, ImageResolution=[512, 512])
        row = {"step": i, "resample_s": (first_resample if i == 0 else s1 - s0), "render_s": s2 - s1, "rss_mib": rss_mib(),
               "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}
        results.append(row)
        print(json.dumps(row), flush=True)
    per_step = [r["resample_s"] + r["render_s"] for r in results]
    growth = (results[-1]["rss_mib"] - results[0]["rss_mib"]) / max(1, len(results) - 1)
    print(json.dumps({"summary": True, "steps_total": len(times), "open_s": open_s,
                      "seconds_per_step": sum(per_step) / len(per_step),
                      "rss_growth_mib_per_step": growth,
                      "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                      "splat_radius_fraction": radius / diagonal, "grid": grid}), flush=True)


main()
