// SPDX-License-Identifier: MIT
#include "ViewerDraw.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace plume::render {

double drawPicture(FrameRenderer& renderer, const Scene& scene, const DrawRequest& r, int fbw,
                   int fbh) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fbw, fbh);
    glClearColor(float(scene.background[0]), float(scene.background[1]), float(scene.background[2]),
                 1);
    glClear(GL_COLOR_BUFFER_BIT);
    if (!r.hasStep || r.width <= 0 || r.height <= 0) return 0;
    const int rw = std::max(1, int(float(r.width) * r.renderScale)),
              rh = std::max(1, int(float(r.height) * r.renderScale));
    if (r.compare && scene.mode != RenderMode::Volume) {
        // The papers' comparison: the point cloud left, the spheres right, one camera.
        Scene left = scene, right = scene;
        left.mode = RenderMode::Points, right.mode = RenderMode::Spheres;
        const int half = r.width / 2;
        renderer.draw(left, std::max(1, rw / 2), rh, r.densityReference);
        renderer.blitToCurrent(r.x, r.y, half, r.height);
        renderer.draw(right, std::max(1, rw / 2), rh, r.densityReference);
        renderer.blitToCurrent(r.x + half, r.y, r.width - half, r.height);
    } else {
        renderer.draw(scene, rw, rh, r.densityReference);
        renderer.blitToCurrent(r.x, r.y, r.width, r.height);
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string pictureKey(const Scene& scene, const DrawRequest& r, std::uint64_t revision) {
    if (r.compare || !r.hasStep) return "";
    char b[160];
    std::snprintf(b, sizeof b, "%d %d %d %d %.9g %.17g %llu\n", r.x, r.y, r.width, r.height,
                  double(r.renderScale), r.densityReference,
                  static_cast<unsigned long long>(revision));
    return b + sceneToJson(scene);
}

bool PictureMemo::mustDraw(const std::string& key) {
    if (!key.empty() && key == mKey) {
        ++mReused;
        return false;
    }
    mKey = key;
    ++mDrawn;
    return true;
}

double drawOrReuse(FrameRenderer& renderer, const Scene& scene, const DrawRequest& r, int fbw,
                   int fbh, const std::string& key, PictureMemo& memo) {
    if (memo.mustDraw(key)) return drawPicture(renderer, scene, r, fbw, fbh);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fbw, fbh);
    glClearColor(float(scene.background[0]), float(scene.background[1]), float(scene.background[2]),
                 1);
    glClear(GL_COLOR_BUFFER_BIT);
    renderer.blitToCurrent(r.x, r.y, r.width, r.height);
    return 0;
}

}  // namespace plume::render
