// Messages render has for a person but no caller to return them to (a uniform a shader lacks, in a
// release build where that is no error): render prints nothing itself, it hands each message to
// the sink the application sets (app/common/RenderSetup.h: stderr, "ClearView: ..."). Until a
// sink is set the messages are dropped. The sink may be called from any thread that renders.
#pragma once

#include <string_view>

namespace clearview::render {

using DiagnosticSink = void (*)(std::string_view message);

// Where diagnostics go from now on; nullptr drops them.
void setDiagnosticSink(DiagnosticSink sink);

// Hands `message` (one line, no newline) to the sink.
void diagnostic(std::string_view message);

}  // namespace clearview::render
