// SPDX-License-Identifier: MIT
#include "CameraFlags.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "plume/Error.h"
#include "plume/ingest/Extent.h"
#include "plume/render/Framing.h"

namespace plume::cli {

namespace {

std::array<double, 3> parseVector(const std::string& flag, const std::string& text) {
    std::array<double, 3> v{};
    char c1 = 0, c2 = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2]) || c1 != ',' || c2 != ',' || (in >> extra) ||
        !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }))
        throw plume::UsageError(flag + " '" + text + "': expected X,Y,Z (three finite numbers)");
    return v;
}

render::Box boxOf(const ingest::Bounds& b) {
    return {{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}};
}

/// A file's own string attribute: the demos carry PlumeView ("-z": the Karman street seen from
/// above) and PlumeFrame ("range": their flows spread far beyond the first step).
std::optional<std::string> fileSays(const ingest::Dataset& dataset, const std::string& key) {
    for (const auto& [name, value] : dataset.properties())
        if (name == key) return value;
    return std::nullopt;
}

}  // namespace

void CameraFlags::add(CLI::App& cmd) {
    cmd.add_option(
        "--view", view,
        "Look along +x, -x, +y, -y, +z, -z or iso (as ParaView's view buttons; -z: from above)");
    cmd.add_option("--azimuth", azimuth, "Camera azimuth about +z from +x, degrees");
    cmd.add_option("--elevation", elevation, "Camera elevation above the xy plane, degrees");
    cmd.add_option("--zoom", zoom, "Nearer (> 1) or farther (< 1) than the fit");
    cmd.add_option("--distance", distance,
                   "Camera distance from the target, world units (default: fit the data)");
    cmd.add_option("--target", target,
                   "Point the camera looks at, X,Y,Z in world units (default: the data's centre)");
    cmd.add_option("--up", up, "The picture's up direction X,Y,Z (default 0,0,1)");
    cmd.add_option(
        "--frame", frame,
        "What the camera fits: first (the robust extent of the file's first step, the default: one "
        "camera "
        "for every picture of a file) or range (over the steps drawn; the demos' default)");
    cmd.add_flag("--time-label", timeLabel, "Show t and the step, top left");
    cmd.add_flag("--axes", axes, "Show the x, y, z axes triad, bottom left");
    cmd.add_flag("--outline", outline, "Show the outline of the framed box");
}

void CameraFlags::apply(render::Scene& scene, const ingest::Dataset& dataset,
                        bool fromSceneFile) const {
    render::Camera& c = scene.camera;
    if (!view.empty())
        render::applyViewDirection(c, render::parseViewDirection(view));
    else if (!azimuth && !elevation && !fromSceneFile)
        if (const auto v = fileSays(dataset, "PlumeView"))
            render::applyViewDirection(c, render::parseViewDirection(*v));
    if (azimuth) c.azimuthDeg = *azimuth;
    if (elevation) c.elevationDeg = std::clamp(*elevation, -89.9, 89.9);
    if (zoom) {
        if (!(*zoom > 0 && std::isfinite(*zoom)))
            throw plume::UsageError("--zoom must be a positive number");
        c.zoom = *zoom;
    }
    if (distance) {
        if (!(*distance > 0 && std::isfinite(*distance)))
            throw plume::UsageError("--distance must be positive (world units)");
        c.distance = *distance;
    }
    if (!target.empty()) c.target = parseVector("--target", target);
    if (!up.empty()) {
        const auto u = parseVector("--up", up);
        if (u[0] == 0 && u[1] == 0 && u[2] == 0)
            throw plume::UsageError("--up must not be the zero vector");
        c.up = u;
    }
    if (timeLabel) scene.overlays.timeLabel = true;
    if (axes) scene.overlays.axes = true;
    if (outline) scene.overlays.outline = true;
    if (!frame.empty() && frame != "first" && frame != "range")
        throw plume::UsageError("--frame '" + frame + "': expected first or range");
}

void CameraFlags::frameScene(render::Scene& scene, const ingest::Dataset& dataset,
                             const StepRange& range, double pad) const {
    const auto fromFile = fileSays(dataset, "PlumeFrame");
    const std::string how = !frame.empty() ? frame : fromFile == "range" ? "range" : "first";
    ingest::Bounds box;
    // "first": the file's first step, whatever is drawn (one camera for every picture of a
    // file); "range": at most kFrameSamples steps spread evenly over it, both ends included.
    const std::size_t n = how == "first" ? 1 : std::min(range.size(), kFrameSamples);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = how == "first" ? 0
                              : n == 1       ? range.first
                                             : range.first + k * (range.size() - 1) / (n - 1);
        try {
            box.extend(i == 0 ? dataset.firstStepExtent().box : dataset.stepExtent(i).box);
        } catch (const std::exception&) {
            // A step that cannot be read is reported where it is drawn; the others frame.
        }
    }
    if (box.empty()) return;
    scene.camera.frame = render::padded(boxOf(box), pad);
}

}  // namespace plume::cli
