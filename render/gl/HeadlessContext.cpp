#include "render/gl/HeadlessContext.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstring>
#include <vector>

#include "core/Error.h"

namespace clearview::render::gl {

struct HeadlessContext::Impl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
};

namespace {

bool hasExtension(const char* list, const char* name) {
    if (!list)
        return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return true;
    return false;
}

EGLDisplay openDisplay() {
    const char* clientExts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (hasExtension(clientExts, "EGL_MESA_platform_surfaceless")) {
        EGLDisplay d =
            eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr))
            return d;
    }
    if (hasExtension(clientExts, "EGL_EXT_platform_device") &&
        hasExtension(clientExts, "EGL_EXT_device_enumeration")) {
        EGLint count = 0;
        eglQueryDevicesEXT(0, nullptr, &count);
        std::vector<EGLDeviceEXT> devices(std::size_t(std::max(count, 0)));
        if (count > 0 && eglQueryDevicesEXT(count, devices.data(), &count))
            for (EGLDeviceEXT dev : devices) {
                EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, dev, nullptr);
                if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr))
                    return d;
            }
    }
    EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr))
        return d;
    return EGL_NO_DISPLAY;
}

}  // namespace

HeadlessContext::HeadlessContext() : impl_(std::make_unique<Impl>()) {
    impl_->display = openDisplay();
    if (impl_->display == EGL_NO_DISPLAY)
        throw GraphicsError(
            "no EGL display: neither surfaceless Mesa nor an EGL device is available");
    if (!eglBindAPI(EGL_OPENGL_API))
        throw GraphicsError("this EGL cannot create desktop OpenGL contexts");

    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint numConfigs = 0;
    const char* exts = eglQueryString(impl_->display, EGL_EXTENSIONS);
    const bool noConfig = hasExtension(exts, "EGL_KHR_no_config_context") ||
                          hasExtension(exts, "EGL_MESA_configless_context");
    if (!noConfig && (!eglChooseConfig(impl_->display, configAttribs, &config, 1, &numConfigs) ||
                      numConfigs < 1))
        throw GraphicsError("no EGL configuration for desktop OpenGL");

    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                     4,
                                     EGL_CONTEXT_MINOR_VERSION,
                                     5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                     EGL_NONE};
    impl_->context = eglCreateContext(impl_->display, noConfig ? EGL_NO_CONFIG_KHR : config,
                                      EGL_NO_CONTEXT, contextAttribs);
    if (impl_->context == EGL_NO_CONTEXT) {
        const EGLint error = eglGetError();  // before eglTerminate resets it
        eglTerminate(impl_->display);
        char code[16];
        std::snprintf(code, sizeof code, "%x", unsigned(error));
        throw GraphicsError("OpenGL 4.5 core is not available on this system (EGL error 0x" +
                            std::string(code) + ")");
    }
    makeCurrent();
}

HeadlessContext::~HeadlessContext() {
    if (impl_->display != EGL_NO_DISPLAY) {
        eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (impl_->context != EGL_NO_CONTEXT)
            eglDestroyContext(impl_->display, impl_->context);
        eglTerminate(impl_->display);
    }
}

void HeadlessContext::makeCurrent() {
    if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context))
        throw GraphicsError("cannot make the headless OpenGL context current");
}

std::string HeadlessContext::description() const {
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return std::string(version ? version : "?") + " / " + (renderer ? renderer : "?");
}

}  // namespace clearview::render::gl
