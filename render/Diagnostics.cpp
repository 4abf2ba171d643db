#include "render/Diagnostics.h"

#include <atomic>

namespace clearview::render {

namespace {

std::atomic<DiagnosticSink> sink{nullptr};

}  // namespace

void setDiagnosticSink(DiagnosticSink s) {
    sink.store(s);
}

void diagnostic(std::string_view message) {
    if (const DiagnosticSink s = sink.load())
        s(message);
}

}  // namespace clearview::render
