// SPDX-License-Identifier: MIT
// How the camera frames the data (issue 19): the axis views of ParaView's toolbar, the tight fit
// of a box (every corner inside the picture, not the bounding sphere), the reset, and the box
// the commands frame: the robust extent of the data (ingest/Extent.h), so one outlier does not
// shrink the picture. Plain values, no GL.
#pragma once
#include <array>
#include <string>

#include "plume/render/Scene.h"

namespace plume::render {

/// The direction the camera looks along, as ParaView's "set view direction to +X" buttons:
/// PlusX looks along +x (the camera on the -x side). Iso looks along (-1, -1, -1).
enum class ViewDirection { PlusX, MinusX, PlusY, MinusY, PlusZ, MinusZ, Iso };
/// "+x", "-x", "+y", "-y", "+z", "-z", "iso"; throws plume::UsageError listing them.
ViewDirection parseViewDirection(const std::string& text);
const char* viewDirectionName(ViewDirection d) noexcept;
/// Points `camera` along `d` (azimuth, elevation, up; +-z views put +y up on the screen); keeps
/// its target, distance and zoom.
void applyViewDirection(Camera& camera, ViewDirection d);

/// The camera's frame: unit vectors to the right of the picture, up on it, and back towards
/// the eye from the target (world axes).
struct CameraBasis {
    std::array<double, 3> right, up, back;
};
CameraBasis cameraBasis(const Camera& camera);

/// Where the camera looks from and at (frame-relative, like lo / hi): the target (the camera's,
/// else the framed box's centre) and the distance (the camera's, else the fit / zoom). The framed
/// box is camera.frame when set (tight fit: every corner inside the picture, 4 % margin), else
/// the bounding sphere of [lo, hi].
struct CameraPlacement {
    std::array<double, 3> target;
    double distance = 0;
};
CameraPlacement placeCamera(const Camera& camera, const double lo[3], const double hi[3],
                            const double frameOrigin[3], double aspect);
/// Fixes the target and distance the camera now shows (world units), so a pan or a zoom starts
/// from the picture on the screen.
void pinCamera(Camera& camera, const double lo[3], const double hi[3], const double frameOrigin[3],
               double aspect);
/// Back to the fit: no target, distance 0, zoom 1; the direction is kept (ParaView's reset).
void resetCamera(Camera& camera);

/// `box` grown by `pad` on every side (e.g. the kernel radius, so the density's rim is inside).
Box padded(const Box& box, double pad);

}  // namespace plume::render
