// SPDX-License-Identifier: MIT
// Image-space silhouettes of the second paper (section 3.2) on the CPU: the reference that
// shaders/compose.frag is held to, and the documentation of the sign convention.
//
// z is the linear eye-space depth (distance along the view axis, world units), not the
// hyperbolic depth buffer, so a threshold means the same depth step anywhere in the view and
// under rotation. L(p) = sum over the 8 neighbours q of max(0, z(q) - z(p)): only positive
// differences, i.e. neighbours *behind* p. A depth discontinuity therefore marks one line of
// pixels on its near (occluding) side and none on the far side (no double lines); a crease (a
// discontinuity of the first derivative only) is marked on at most one side. Pixels outside
// the image count as the centre pixel (no edge along the border).
#pragma once
#include <cstdint>
#include <vector>

namespace plume::render {

/// Linear eye-space depth of a window depth d in [0, 1] for a perspective projection with
/// planes `nearPlane`, `farPlane` (glm::perspective, default glDepthRange): d = 1 gives far.
double linearDepth(double windowDepth, double nearPlane, double farPlane) noexcept;
/// The inverse: the window depth of eye depth z.
double windowDepth(double eyeDepth, double nearPlane, double farPlane) noexcept;

/// L(p) for every pixel of a w x h image of eye depths (row-major).
std::vector<float> depthLaplacian(const std::vector<float>& eyeDepth, int width, int height);
/// 1 where L(p) > threshold (world units), else 0.
std::vector<std::uint8_t> depthEdges(const std::vector<float>& eyeDepth, int width, int height,
                                     double threshold);

}  // namespace plume::render
