// One headless GL 4.5 context for a whole GL test binary. Tests that need GL call requireGl(),
// which skips the test with the reason when no context can be had (never a silent pass).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "render/gl/HeadlessContext.h"

namespace clearview::test {

inline std::unique_ptr<render::gl::HeadlessContext>& glContext() {
    static std::unique_ptr<render::gl::HeadlessContext> ctx;
    return ctx;
}

inline std::string& glFailure() {
    static std::string why;
    return why;
}

inline bool haveGl() {
    static bool tried = false;
    if (!tried) {
        tried = true;
        try {
            glContext() = std::make_unique<render::gl::HeadlessContext>();
        } catch (const std::exception& e) {
            glFailure() = e.what();
        }
    }
    return glContext() != nullptr;
}

}  // namespace clearview::test

#define REQUIRE_GL()                                                             \
    do {                                                                         \
        if (!::clearview::test::haveGl())                                        \
            GTEST_SKIP() << "no OpenGL 4.5: " << ::clearview::test::glFailure(); \
    } while (0)
