// What the application embeds in its binaries at build time (cmake/EmbedFiles.cmake): the view
// presets (resources/presets/*.json) and the transfer-function presets
// (resources/transfer-functions/*.json), under their paths relative to resources/. The renderer
// embeds only what it draws with (its shaders and the skin and bone LUTs, render/Embedded.h).
#pragma once

#include "render/Embedded.h"

namespace clearview::embedded {

// presets/*.json, transfer-functions/*.json, segment-colors/anatomy-colors.tsv and
// segment-colors/anatomy-codes.tsv
const Table& appResources();

}  // namespace clearview::embedded
