// SPDX-License-Identifier: MIT
#include "GlContext.h"

#include <epoxy/gl.h>

#include <map>
#include <mutex>
#include <vector>

#include "plume/Error.h"

namespace plume::render {

namespace {

// EGL displays are per process and eglInitialize does not count: one eglTerminate would end every
// context on the display. Several HeadlessContexts (the tests' static ones) share one display, so
// it is terminated when the last of them goes.
std::mutex gDisplayMutex;
std::map<EGLDisplay, int> gDisplayUsers;

void useDisplay(EGLDisplay d) {
    const std::lock_guard<std::mutex> lock(gDisplayMutex);
    ++gDisplayUsers[d];
}

void releaseDisplay(EGLDisplay d) {
    const std::lock_guard<std::mutex> lock(gDisplayMutex);
    auto it = gDisplayUsers.find(d);
    if (it != gDisplayUsers.end() && --it->second > 0) return;
    if (it != gDisplayUsers.end()) gDisplayUsers.erase(it);
    eglTerminate(d);
}

EGLContext createContext(EGLDisplay display) {
    if (!eglBindAPI(EGL_OPENGL_API)) return EGL_NO_CONTEXT;
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint n = 0;
    if (!eglChooseConfig(display, configAttribs, &config, 1, &n) || n < 1) config = nullptr;
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                     4,
                                     EGL_CONTEXT_MINOR_VERSION,
                                     5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                     EGL_NONE};
    return eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs);
}

}  // namespace

HeadlessContext::HeadlessContext() {
    std::string tried;
    // NVIDIA and other drivers: the first EGL device. Mesa without a GPU: surfaceless.
    if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration")) {
        EGLDeviceEXT devices[8];
        EGLint count = 0;
        if (eglQueryDevicesEXT(8, devices, &count))
            for (EGLint i = 0; i < count && mContext == EGL_NO_CONTEXT; ++i) {
                EGLDisplay d =
                    eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                EGLint major = 0, minor = 0;
                if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor)) continue;
                const EGLContext c = createContext(d);
                useDisplay(d);
                if (c != EGL_NO_CONTEXT)
                    mDisplay = d, mContext = c;
                else
                    releaseDisplay(d);
            }
        tried += "EGL devices; ";
    }
    if (mContext == EGL_NO_CONTEXT) {
        EGLDisplay d =
            eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        EGLint major = 0, minor = 0;
        if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) {
            const EGLContext c = createContext(d);
            useDisplay(d);
            if (c != EGL_NO_CONTEXT)
                mDisplay = d, mContext = c;
            else
                releaseDisplay(d);
        }
        tried += "Mesa surfaceless";
    }
    if (mContext == EGL_NO_CONTEXT)
        throw plume::Error("no headless OpenGL 4.5 core context (tried " + tried + ")");
    makeCurrent();
}

HeadlessContext::~HeadlessContext() {
    if (mDisplay != EGL_NO_DISPLAY) {
        if (eglGetCurrentContext() == mContext)
            eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (mContext != EGL_NO_CONTEXT) eglDestroyContext(mDisplay, mContext);
        releaseDisplay(mDisplay);
    }
}

void HeadlessContext::makeCurrent() {
    if (!eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, mContext))
        throw plume::Error("eglMakeCurrent failed");
}

std::string HeadlessContext::renderer() const {
    return std::string(reinterpret_cast<const char*>(glGetString(GL_RENDERER))) + ", OpenGL " +
           reinterpret_cast<const char*>(glGetString(GL_VERSION));
}

}  // namespace plume::render
