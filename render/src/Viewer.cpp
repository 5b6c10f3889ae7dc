// SPDX-License-Identifier: MIT
// runViewer: the window, the ImGui context and one ViewerLoop, which puts the pieces together
// once per frame: the camera (ViewerCamera), the playhead (ViewerPlayer), the panels
// (ViewerPanels) and the picture (ViewerDraw).
#include "plume/render/Viewer.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>

#include "ViewerCamera.h"
#include "ViewerDraw.h"
#include "ViewerPanels.h"
#include "ViewerPlayer.h"
#include "ViewerPreview.h"
#include "ViewerWindow.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/render/ColourMap.h"
#include "plume/render/Overlays.h"

namespace plume::render {

namespace {

using Clock = std::chrono::steady_clock;

/// What the legend's colours show: "|velocity|" for a vector's magnitude, "velocity[0]" for a
/// component, and how the range was chosen.
std::string legendLabel(const Scene& scene, const std::vector<std::string>& attributes,
                        FrameRenderer& renderer) {
    const std::string& a = scene.particles.colourAttribute;
    const bool vector =
        std::find(attributes.begin(), attributes.end(), a + "[0]") != attributes.end();
    (void)renderer;
    return (vector ? "|" + a + "|" : a) + "  " + colourRangeNote(scene.particles);
}

/// The timeline along the bottom: playback, scrubber, cells, and the status line.
void timelineWindow(const ViewerLayout& layout, ViewerPlayer& player, cache::StepCache& steps,
                    const std::string& status) {
    ImGui::SetNextWindowPos(ImVec2(0, float(layout.pictureHeight)), ImGuiCond_Always);
    ImGui::SetNextWindowSize(
        ImVec2(float(layout.pictureX + layout.pictureWidth), layout.timelineHeight),
        ImGuiCond_Always);
    ImGui::Begin("Timeline", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoScrollbar);
    player.timeline(steps);
    ImGui::TextUnformatted(status.c_str());
    ImGui::End();
}

int colourMapIndex(const std::string& name) {
    const auto& maps = colourMaps();
    for (std::size_t i = 0; i < maps.size(); ++i)
        if (maps[i].name == name) return int(i);
    return 0;
}

/// One viewer session inside an open window: its scene, renderer, panels and playhead.
class ViewerLoop {
  public:
    ViewerLoop(ViewerWindow& window, ImGuiSession& keys, cache::StepCache& steps,
               cache::DensityReference& reference, const ViewerOptions& options)
        : mWindow(window),
          mKeys(keys),
          mSteps(&steps),
          mReference(reference),
          mOptions(options),
          mScene(options.scene),
          mArrows(options.arrows, options.kernelRadius),
          mQuery(options.query, options.initialQuery),
          mCamera(window.get()),
          mPlayer(steps.playback(), options.play, reference, options.startStep),
          mPreview(options.preview),
          mProducts(mOptions.products ? std::optional(mOptions.products(mScene)) : std::nullopt) {
        mUi.aoSamples = mScene.ambientOcclusion.samples;
        mUi.colourIndex = colourMapIndex(mScene.colourMap);
        mRenderer.volume().setGpuBudget(options.gpuMemoryBudget);
        mRenderer.addGeometryPass(
            [this](const Scene& sc, const ViewSetup& v, int, int) { mArrows.draw(sc, v); });
    }

    /// One frame: input, products, playhead, panels, picture.
    void frame() {
        const auto frameStart = Clock::now();
        int fbw = 0, fbh = 0;
        mWindow.framebufferSize(fbw, fbh);
        mLayout = viewerLayout(fbw, fbh);
        // Issue 20: a coarser ray step and resolution while the camera moves (Scene::motion).
        const bool moving =
            mCamera.update(mScene, mRenderer, pictureAspect()) && mScene.motion.enabled;
        followProducts();
        act(keyboardActions(mKeys.takeKeyPresses(), mUi, mScene));
        cache::StepView view;  // pending, nothing to show, while its preview comes first
        view.step = mPlayer.current();
        if (!previewFirst()) view = mPlayer.advance(*mSteps);
        show(view);
        mPlayhead = view.state == cache::StepView::State::Failed ? Playhead::Failed
                    : view.state == cache::StepView::State::Ready && view.data.get() == mShown
                        ? Playhead::Shown
                        : Playhead::Pending;
        if (mPlayhead == Playhead::Failed) mPlayheadError = stepStateText(view, mPlayer.current());
        panels(view);
        // GL's rows go up: the picture's bottom edge sits on the timeline.
        const DrawRequest request{mLayout.pictureX,
                                  fbh - mLayout.pictureHeight,
                                  mLayout.pictureWidth,
                                  mLayout.pictureHeight,
                                  mUi.renderScale * (moving ? float(mScene.motion.scale) : 1.0f),
                                  mUi.compare,
                                  mShown != nullptr,
                                  pictureReference()};
        // An unchanged still picture is shown again, not drawn (PictureMemo); the panel keeps
        // the time of the last one drawn.
        const Scene drawn = moving ? whileMoving(mScene) : mScene;
        const std::string key =
            pictureKey(drawn, request, mRenderer.revision() + mArrows.revision());
        const std::size_t before = mPicture.drawn();
        const double seconds = drawOrReuse(mRenderer, drawn, request, fbw, fbh, key, mPicture);
        mPictureFrame = !request.hasStep             ? PictureFrame::None
                        : mPicture.drawn() != before ? PictureFrame::Drawn
                                                     : PictureFrame::Reused;
        if (mPictureFrame == PictureFrame::Drawn) mUi.renderMs = 1e3 * seconds;
        // The frame period, ImGui's drawing and the swap included.
        mUi.frameMs = 1e3 * std::chrono::duration<double>(frameStart - mLastFrame).count();
        mLastFrame = frameStart;
    }

    /// What the last frame did with the picture: no step yet, drew it, or showed it again.
    enum class PictureFrame { None, Drawn, Reused };
    PictureFrame pictureFrame() const noexcept { return mPictureFrame; }

    /// Whether the step under the playhead is on the screen, failed, or still on its way.
    enum class Playhead { Pending, Shown, Failed };
    Playhead playhead() const noexcept { return mPlayhead; }
    /// What the picture shows of the step under the playhead (the first-picture harness).
    enum class Picture { Nothing, Preview, Exact, Failed };
    Picture picture() const noexcept {
        return mPlayhead == Playhead::Shown    ? Picture::Exact
               : mPlayhead == Playhead::Failed ? Picture::Failed
               : mShowingPreview               ? Picture::Preview
                                               : Picture::Nothing;
    }
    /// The GPU residency line (gpuResidencyLine) printed on leaving after --frames.
    void printGpuResidency() {
        std::printf("viewer: %s\n", gpuResidencyLine(mRenderer.volume().residency()).c_str());
    }
    /// Stops the playhead where it is (a scripted run waiting for its screenshot).
    void stopPlaying() {
        if (mPlayer.playing()) mPlayer.togglePlay();
    }

    /// The screenshot written on leaving (exitAfterFrames) of the step under the playhead, only
    /// once it is shown; why it was not written as a message ("" none).
    std::string leave(double waitedSeconds) {
        if (mOptions.screenshot.empty() || !mOptions.exitAfterFrames) return "";
        const std::string step = "step " + std::to_string(mPlayer.current());
        if (mPlayhead == Playhead::Failed)
            return mPlayheadError + ": no screenshot written (" + mOptions.screenshot + ")";
        if (mPlayhead == Playhead::Pending)
            return step + " was not ready after " + std::to_string(int(waitedSeconds)) +
                   " s (the window closed, or the wait ran out): no screenshot written (" +
                   mOptions.screenshot + ")";
        screenshot(mOptions.screenshot);
        if (mUi.statusFailed) return mUi.status;
        std::printf("screenshot of %s written to %s\n", step.c_str(), mOptions.screenshot.c_str());
        return "";
    }

  private:
    /// A mode or attribute switch that needs other products: another cache makes them.
    void followProducts() {
        if (!mOptions.reopen || !mProducts) return;
        cache::ProductRequest wanted = mOptions.products(mScene);  // request sets, compared
        if (wanted == *mProducts) return;
        mProducts = std::move(wanted);
        mSteps = &mOptions.reopen(mScene);
        mShown = nullptr;
    }

    /// Uploads the step the playhead shows when it changed (while the playhead waits on an
    /// exact bake in volume mode, that step's preview when there is one); the arrows and the
    /// query follow it.
    void show(const cache::StepView& view) {
        const bool waiting = view.state == cache::StepView::State::Pending && mScene.needsDensity();
        if (const auto preview = mPreview.update(mPlayer.current(), waiting)) {
            if (preview.get() != mShown) {
                mHold = preview;  // its maximum is not noted: the reference stays the exact's
                mShown = mHold.get();
                mRenderer.upload(*mHold);
                mShowingPreview = true;
            }
        } else if (view.data && (view.data.get() != mShown || mShowingPreview)) {
            mHold = view.data;
            mShown = mHold.get();
            mRenderer.show(*mHold);  // from the GPU when still resident (--gpu-memory)
            mReference.noteStep(mHold->meta.maxDensity);
            mShowingPreview = false;
            noteGpuBudget(std::size_t(mHold->meta.step));
        }
        mArrows.update(mScene, mShown);
        mQuery.update(mShown, mRenderer);
    }

    /// A step whose volume alone exceeds the GPU budget: said in the panel while it is shown,
    /// and once on stderr.
    void noteGpuBudget(std::size_t step) {
        const GpuResidency g = mRenderer.volume().residency();
        mUi.gpuWarning = g.overBudgetBytes ? gpuOverBudgetText(step, g) : "";
        if (!mUi.gpuWarning.empty() && !mGpuWarned)
            std::fprintf(stderr, "warning: %s\n", mUi.gpuWarning.c_str()), mGpuWarned = true;
    }

    /// An unbaked step under the playhead that nothing is working on yet: its preview is made
    /// first, alone (on 2 cores the exact bake beside it made it 10x slower), then the exact
    /// step is asked for. Pending until then.
    bool previewFirst() {
        const std::size_t step = mPlayer.current();
        if (!mScene.needsDensity() || mPreview.resolved(step) ||
            mSteps->state(step) != cache::StepState::Absent)
            return false;
        mPreview.update(step, true);  // starts it (or collects it)
        return !mPreview.resolved(step);
    }

    /// A preview shown before any exact step is normalised by its own maximum.
    std::optional<double> previewReference() const {
        if (mShowingPreview && mReference.source() == cache::DensityReference::Source::None)
            return mShown->meta.maxDensity;
        return std::nullopt;
    }
    double pictureReference() const { return previewReference().value_or(mReference.value()); }

    double pictureAspect() const {
        return double(mLayout.pictureWidth) / double(mLayout.pictureHeight);
    }

    void panels(const cache::StepView& view) {
        PanelContext context{mScene, mUi,        mRenderer, mArrows,
                             mQuery, mReference, mOptions,  previewReference()};
        mLastView = view;
        act(sideBar(context, *mSteps, mLayout));
        legendWindow(mScene, mRenderer, legendLabel(mScene, mOptions.attributes, mRenderer),
                     mLayout);
        timelineWindow(mLayout, mPlayer, *mSteps, statusLine(view));
        overlays();
        helpPanel(mUi, mLayout);
    }

    /// "t = 0.45  step 3 of 0..59  |  58 fps  |  cache: 12 steps, 310 / 1024 MiB, step 3 ready"
    std::string statusLine(const cache::StepView& view) const {
        const cache::StepCacheStats st = mSteps->stats();
        char b[256];
        std::snprintf(
            b, sizeof b,
            "   |   %.0f fps (%.1f ms)   |   cache: %zu steps, %.0f / %.0f MiB, %zu queued",
            mUi.frameMs > 0 ? 1e3 / mUi.frameMs : 0.0, mUi.frameMs, st.residentSteps,
            plume::toMiB(double(st.residentBytes)), plume::toMiB(double(st.budgetBytes)),
            st.ioQueue + st.computeQueue);
        const cache::PlayOrder order = mSteps->playback().order;
        const std::string time = mShown
                                     ? timeLabel(mShown->meta.time, std::size_t(mShown->meta.step),
                                                 order.first, order.last)
                                     : "step " + std::to_string(mPlayer.current());
        return time + b +
               (view.state == cache::StepView::State::Ready
                    ? ""
                    : "   |   " + stepStateText(view, mPlayer.current()));
    }

    /// The time label, triad and outline over the picture (Overlays.h), ImGui's font.
    void overlays() {
        if (!mShown) return;
        double lo[3], hi[3], origin[3];
        mRenderer.bounds(mScene, lo, hi, origin);
        const cache::PlayOrder order = mSteps->playback().order;
        const OverlayPicture o = overlayGeometry(
            mScene, mRenderer.view(mScene, pictureAspect()), lo, hi, origin, mLayout.pictureWidth,
            mLayout.pictureHeight,
            timeLabel(mShown->meta.time, std::size_t(mShown->meta.step), order.first, order.last),
            1);
        ImDrawList* dl = ImGui::GetBackgroundDrawList();
        const float x0 = float(mLayout.pictureX), y0 = float(mLayout.pictureY);
        auto colour = [](const std::array<std::uint8_t, 3>& c) {
            return IM_COL32(c[0], c[1], c[2], 255);
        };
        for (const OverlayLine& l : o.lines)
            dl->AddLine(ImVec2(x0 + float(l.x0), y0 + float(l.y0)),
                        ImVec2(x0 + float(l.x1), y0 + float(l.y1)), colour(l.colour), 1.5f);
        for (const OverlayText& t : o.texts)
            dl->AddText(ImVec2(x0 + float(t.x), y0 + float(t.y)), colour(t.colour), t.text.c_str());
        if (mShowingPreview)  // under the time label, in the picture's top left corner
            dl->AddText(ImVec2(x0 + 10, y0 + 32), IM_COL32(235, 150, 0, 255),
                        mOptions.previewLabel.c_str());
    }

    /// What a button or a key asked for.
    void act(const PanelActions& a) {
        if (a.togglePlay) mPlayer.togglePlay();
        if (a.stepBy) mPlayer.stepBy(a.stepBy, *mSteps);
        if (a.jumpToLast) mPlayer.jumpToEnd(*a.jumpToLast, *mSteps);
        if (a.resetCamera) resetCamera(mScene.camera);
        if (a.view) applyViewDirection(mScene.camera, *a.view);
        if (a.quit) mWindow.close();
        if (a.screenshot && !mShown)
            mUi.status = "no screenshot: " + stepStateText(mLastView, mPlayer.current()) +
                         ", nothing is shown yet",
            mUi.statusFailed = true;
        else if (a.screenshot)
            screenshot(mOptions.screenshot.empty() ? defaultScreenshot : mOptions.screenshot);
        if (a.saveScene) {
            Scene saved = mScene;
            saved.step = mPlayer.current();  // the scene file holds the step (issue 19)
            attempt([&] { saveScene(saved, mOptions.sceneFile); }, mOptions.sceneFile);
        }
    }

    /// A button that cannot write says why in the panel (issue 12); the viewer goes on.
    void attempt(const std::function<void()>& write, const std::string& path) {
        try {
            write();
            mUi.status = "wrote " + path, mUi.statusFailed = false;
        } catch (const std::exception& e) {
            mUi.status = e.what(), mUi.statusFailed = true;
        }
    }

    /// The picture as it is on the screen (its size, the overlays drawn in), into a PNG.
    void screenshot(const std::string& path) {
        attempt(
            [&] {
                const int w = mLayout.pictureWidth, h = mLayout.pictureHeight;
                Image img = mRenderer.render(mScene, w, h, mReference.value());
                mPicture.forget();  // the renderer's frame is the screenshot's now
                double lo[3], hi[3], origin[3];
                mRenderer.bounds(mScene, lo, hi, origin);
                const cache::PlayOrder order = mSteps->playback().order;
                const int scale = overlayScale(w, h);
                const std::string label =
                    mShown ? timeLabel(mShown->meta.time, std::size_t(mShown->meta.step),
                                       order.first, order.last)
                           : "";
                drawOverlays(img,
                             overlayGeometry(mScene, mRenderer.view(mScene, double(w) / h), lo, hi,
                                             origin, w, h, label, scale),
                             scale);
                writePng(img, path);
            },
            path);
    }

    ViewerWindow& mWindow;
    ImGuiSession& mKeys;
    cache::StepCache* mSteps;
    cache::DensityReference& mReference;
    const ViewerOptions& mOptions;
    Scene mScene;
    ViewerUi mUi;
    FrameRenderer mRenderer;
    ViewerArrows mArrows;
    ViewerQuery mQuery;
    ViewerCamera mCamera;
    ViewerPlayer mPlayer;
    ViewerPreview mPreview;
    bool mShowingPreview = false;
    std::optional<cache::ProductRequest> mProducts;  // what the running cache makes
    ViewerLayout mLayout;
    cache::StepView mLastView;
    const cache::BakedStep* mShown = nullptr;
    std::shared_ptr<const cache::BakedStep> mHold;
    Clock::time_point mLastFrame = Clock::now();
    Playhead mPlayhead = Playhead::Pending;
    std::string mPlayheadError;
    PictureMemo mPicture;
    PictureFrame mPictureFrame = PictureFrame::None;
    bool mGpuWarned = false;  // the over-budget warning went to stderr
};

/// Frame periods of a scripted run (--frames), printed on leaving: those that drew their picture
/// and those that showed the last one again (issue 20's honest count of the viewer's rate).
struct FramePeriods {
    std::size_t drawn = 0, reused = 0;
    double drawnSeconds = 0, reusedSeconds = 0;
    void note(ViewerLoop::PictureFrame f, double seconds) {
        if (f == ViewerLoop::PictureFrame::None) return;
        const bool drew = f == ViewerLoop::PictureFrame::Drawn;
        (drew ? drawn : reused) += 1;
        (drew ? drawnSeconds : reusedSeconds) += seconds;
    }
    void print() const {
        auto ms = [](double s, std::size_t n) { return n ? 1e3 * s / double(n) : 0.0; };
        std::printf(
            "viewer: %zu frames drew the picture (mean %.1f ms a frame), %zu showed it "
            "again (mean %.1f ms)\n",
            drawn, ms(drawnSeconds, drawn), reused, ms(reusedSeconds, reused));
    }
};

/// The time-to-first-picture harness: says when the window, the first frame, the first preview
/// and the exact step were drawn, from the command's start; true once the exact step (or its
/// failure) is on the screen.
class FirstPictureTimes {
  public:
    explicit FirstPictureTimes(const ViewerOptions& o)
        : mOn(o.firstPictureTimes), mStart(o.started) {
        if (mOn) std::printf("first picture: window open at %.3f s\n", seconds(Clock::now()));
        mWindow = Clock::now();
    }
    bool drawn(ViewerLoop::Picture p) {
        if (!mOn) return false;
        const auto now = Clock::now();
        if (!mFrame) say("first frame", now), mFrame = true;
        if (p == ViewerLoop::Picture::Preview && !mPreview) say("preview", now), mPreview = true;
        if (p == ViewerLoop::Picture::Exact) say("exact step", now);
        if (p == ViewerLoop::Picture::Failed) say("failed step", now);
        return p == ViewerLoop::Picture::Exact || p == ViewerLoop::Picture::Failed;
    }

  private:
    double seconds(Clock::time_point t) const {
        return std::chrono::duration<double>(t - mStart).count();
    }
    void say(const char* what, Clock::time_point t) const {
        std::printf("first picture: %s drawn at %.3f s (%.3f s after the window opened)\n", what,
                    seconds(t), std::chrono::duration<double>(t - mWindow).count());
        std::fflush(stdout);
    }
    bool mOn, mFrame = false, mPreview = false;
    Clock::time_point mStart, mWindow;
};

}  // namespace

void runViewer(cache::StepCache& initialSteps, cache::DensityReference& reference,
               const ViewerOptions& options) {
    ViewerWindow window(options.width, options.height, options.title);
    ImGuiSession imgui(window);
    std::string leavingError;
    {
        ViewerLoop loop(window, imgui, initialSteps, reference,
                        options);  // its GL objects go before the context
        std::size_t frames = 0;
        std::optional<Clock::time_point> waitingSince;
        FirstPictureTimes times(options);
        FramePeriods periods;
        while (!window.shouldClose()) {
            const auto start = Clock::now();
            imgui.beginFrame();
            loop.frame();
            imgui.endFrame();
            window.swapBuffers();  // waits for the picture (llvmpipe finishes before the copy)
            periods.note(loop.pictureFrame(),
                         std::chrono::duration<double>(Clock::now() - start).count());
            if (times.drawn(loop.picture())) break;
            if (!options.exitAfterFrames || ++frames < options.exitAfterFrames) continue;
            // A scripted screenshot waits for the step under the playhead (issue 19: never an
            // empty picture), at most screenshotWaitSeconds.
            if (options.screenshot.empty() || loop.playhead() != ViewerLoop::Playhead::Pending)
                break;
            if (!waitingSince) waitingSince = Clock::now(), loop.stopPlaying();
            if (std::chrono::duration<double>(Clock::now() - *waitingSince).count() >
                options.screenshotWaitSeconds)
                break;
        }
        if (options.exitAfterFrames) periods.print(), loop.printGpuResidency();
        const double waited =
            waitingSince ? std::chrono::duration<double>(Clock::now() - *waitingSince).count()
                         : 0.0;
        leavingError = loop.leave(waited);
    }
    if (!leavingError.empty()) throw plume::Error(leavingError);  // scripts get exit status 1
}

}  // namespace plume::render
