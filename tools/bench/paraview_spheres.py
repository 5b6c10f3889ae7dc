# SPDX-License-Identifier: MIT
# The ParaView 5.11 side of the spheres comparison (issue 8), run by tools/bench/bench_spheres.sh
# under pvbatch + Xvfb: the H5Part reader, the Point Gaussian representation (sphere shader) of
# the same step, coloured by the same attribute at the same radius, the same image size. Prints
# one JSON line: first render (open + read + first render), re-render (camera moved), step change
# (the next step read and rendered), peak RSS.
# Usage: pvbatch paraview_spheres.py FILE RADIUS STEPS WIDTH HEIGHT COLOUR OUT_PNG REPEATS
import json
import resource
import sys
import time

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, H5PartReader, Render,
                             SaveScreenshot, Show)


def main():
    path, radius, steps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    width, height, colour, png, repeats = int(sys.argv[4]), int(sys.argv[5]), sys.argv[6], sys.argv[7], int(sys.argv[8])
    t0 = time.perf_counter()
    reader = H5PartReader(FileName=path)
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if hasattr(reader.TimestepValues, "__len__") else [reader.TimestepValues]
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [width, height]
    view.OrientationAxesVisibility = 0
    display = Show(reader, view)
    display.SetRepresentationType("Point Gaussian")
    display.ShaderPreset = "Sphere"
    display.GaussianRadius = radius
    ColorBy(display, ("POINTS", colour))
    display.RescaleTransferFunctionToDataRange(True, False)
    view.ResetCamera()
    Render(view)
    first = time.perf_counter() - t0
    SaveScreenshot(png, view, ImageResolution=[width, height])

    camera = view.GetActiveCamera()
    rerender = []
    for _ in range(repeats):
        camera.Azimuth(7)
        s = time.perf_counter()
        Render(view)
        rerender.append(time.perf_counter() - s)

    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    change = []
    for t in times[1:steps]:
        s = time.perf_counter()
        scene.AnimationTime = t
        view.ViewTime = t
        Render(view)
        change.append(time.perf_counter() - s)
    rerender.sort()
    change.sort()
    print(json.dumps({"first_s": first, "rerender_s": rerender[len(rerender) // 2],
                      "change_s": change[len(change) // 2] if change else None, "changes": len(change),
                      "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                      "points": reader.GetDataInformation().GetNumberOfPoints()}), flush=True)


main()
