// The numbers GLSL shares with C++, each defined once here (or, for the limits a user meets, by
// the settings that own them) and compiled into every shader as #defines: preprocessShader puts
// shaderConstantDefines() right after each #version line, so no shader spells one of them
// (tests/gl/ShaderConstantsTest.cpp checks both).
#pragma once

#include <string>

#include "core/Volume.h"
#include "render/Clipping.h"
#include "render/ViewSettings.h"
#include "render/passes/LayerKind.h"

namespace clearview::render::gl {

// Layers one frame draws (ViewSettings::kMaxLayers): CV_MAX_LAYERS, lib/layers.glsl's kMaxLayers.
inline constexpr int kMaxLayers = ViewSettings::kMaxLayers;
// Scalar fields one pass samples, the CT and nine segment surfaces: CV_MAX_FIELDS, kMaxFields
// of lib/fields.glsl.
inline constexpr int kMaxFields = 10;
// Clip planes in force at once, the settings' and the hotspot's (render/Clipping.h):
// CV_MAX_CLIP_PLANES, lib/clip.glsl's kMaxClipPlanes.
inline constexpr int kMaxClipPlanes = kMaxActiveClipPlanes;
// Empty-space skipping (render/VolumeTexture.h): voxels per brick side, CV_BRICK; the mip level
// whose cells span kBrick * 2^kCoarseLevel voxels a side, CV_COARSE_LEVEL.
inline constexpr int kBrick = 4;
inline constexpr int kCoarseLevel = 2;
// The 16-bit voxel value an R16_SNORM texel reads as 1.0: a field's value is texel * scale, and
// the CT's scale is this (HU): CV_SNORM16_MAX.
inline constexpr double kSnorm16Max = kVoxelMax;

// Image units the passes write their targets through (render/passes/LayerTargets.h), as
// `layout(binding = CV_IMAGE_...)` in the shaders. A volume layer's colour goes to the normal
// target, so through kImageNormals.
inline constexpr int kImagePositions = 0;
inline constexpr int kImageNormals = 1;
inline constexpr int kImageCurvature = 2;
inline constexpr int kImageProximity = 3;
inline constexpr int kImageShaded = 4;
inline constexpr int kImageUnitCount = 5;

// Texture units (set from C++ as sampler uniforms; GLSL names none): field slot s samples its
// field on unit 2s and its brick maxima on 2s + 1; a pass's inputs (the targets it reads, LUTs,
// the transfer functions) follow, at most kMaxPassInputs of them (the shading pass's six).
constexpr int fieldUnit(int slot) {
    return 2 * slot;
}
constexpr int brickUnit(int slot) {
    return 2 * slot + 1;
}
inline constexpr int kFirstInputUnit = 2 * kMaxFields;
inline constexpr int kMaxPassInputs = 6;
inline constexpr int kTextureUnitCount = kFirstInputUnit + kMaxPassInputs;

// The enums GLSL switches on reach it as numbers: a layer's kind (CV_KIND_*, lib/layers.glsl),
// a surface's shader (CV_SHADER_*, lib/shading.glsl) and the importance mode (CV_IMPORTANCE_*,
// shade.frag), each the C++ enum's own value.

// The #define lines of the constants above that GLSL uses.
inline std::string shaderConstantDefines() {
    auto line = [](const char* name, const std::string& value) {
        return std::string("#define ") + name + " " + value + "\n";
    };
    auto i = [](int v) { return std::to_string(v); };
    return line("CV_MAX_LAYERS", i(kMaxLayers)) + line("CV_MAX_FIELDS", i(kMaxFields)) +
           line("CV_MAX_CLIP_PLANES", i(kMaxClipPlanes)) + line("CV_BRICK", i(kBrick)) +
           line("CV_COARSE_LEVEL", i(kCoarseLevel)) +
           // An occupancy proxy's distance where no face of occupied cells lies on the ray
           // (shaders/extract.frag; render/passes/Passes.h, ProxyPass): beyond any in mm.
           line("CV_PROXY_NONE", "1e30") +
           line("CV_SNORM16_MAX", std::to_string(int(kSnorm16Max)) + ".0") +
           line("CV_IMAGE_POSITIONS", i(kImagePositions)) +
           line("CV_IMAGE_NORMALS", i(kImageNormals)) +
           line("CV_IMAGE_CURVATURE", i(kImageCurvature)) +
           line("CV_IMAGE_PROXIMITY", i(kImageProximity)) +
           line("CV_IMAGE_SHADED", i(kImageShaded)) +
           line("CV_KIND_SURFACE", i(int(LayerKind::Surface))) +
           line("CV_KIND_VOLUME", i(int(LayerKind::Volume))) +
           line("CV_KIND_MESH", i(int(LayerKind::Mesh))) +
           line("CV_SHADER_SKIN", i(int(SurfaceShader::Skin))) +
           line("CV_SHADER_BONE", i(int(SurfaceShader::Bone))) +
           line("CV_SHADER_DIFFUSE", i(int(SurfaceShader::Diffuse))) +
           line("CV_SHADER_GOOCH", i(int(SurfaceShader::Gooch))) +
           line("CV_IMPORTANCE_CURVATURE", i(int(ImportanceMode::Curvature))) +
           line("CV_IMPORTANCE_DISTANCE", i(int(ImportanceMode::Distance))) +
           line("CV_IMPORTANCE_VIEW_DISTANCE", i(int(ImportanceMode::ViewDistance)));
}

}  // namespace clearview::render::gl
