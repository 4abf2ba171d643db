// How a layer is drawn: ray-cast to a surface, integrated as a volume, or rasterised as a mesh.
// Its values reach GLSL as CV_KIND_* (render/gl/ShaderConstants.h, lib/layers.glsl's kKind*).
#pragma once

namespace clearview::render {

enum class LayerKind { Surface = 0, Volume = 1, Mesh = 2 };

}  // namespace clearview::render
