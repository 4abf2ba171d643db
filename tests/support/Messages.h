// Small helpers the tests share.
#pragma once

#include <exception>
#include <functional>
#include <string>

namespace clearview::test {

// What `f` throws, as its message; "(nothing thrown)" when it returns.
inline std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(nothing thrown)";
}

}  // namespace clearview::test
