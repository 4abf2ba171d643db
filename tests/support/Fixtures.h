// Settings the render-level tests draw with. They are fixtures, not the application's presets:
// the GLSL/C++ twins and the baselines must not change when a preset does (the window's and the
// CLI's skin-bone default is app::skinBonePreset, app/common/Presets.h).
#pragma once

#include "render/ViewSettings.h"

namespace clearview::test {

// Skin at -500 HU (skin shader) in front of bone at 200 HU (bone shader), anterior view.
render::ViewSettings skinAndBone();

}  // namespace clearview::test
