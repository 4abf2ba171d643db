// Stage 1, shading: everything about a layer's pixel that does not depend on the hotspot, so that
// moving the hotspot only blends (composite.frag).
// In:  per layer i (array layer i): uPositions (LPS mm, t; t < 0 on a miss), uNormals (unit normal,
//      or a volume layer's premultiplied colour), uCurvature, uProximity (mm along -N, -1 none);
//      per-layer shader (CV_LAYER_SHADERS) and albedo, ambient, the light's position, the LUTs; the importance
//      measure (CV_IMPORTANCE) and its distance scale (mm); the CT (field 0) and the window and
//      level (HU) that cut faces show it at.
// Out: uShadedOut layer i = (t as float bits, colour rg and ba as two half pairs, importance I as
//      float bits): the shaded surface colour with alpha 1, or a volume layer's premultiplied
//      colour; I of docs/RENDERING.md, 6.4 (1 where undefined). t < 0 where layer i has no hit.
//      A cut face (normal w = 2) shows the CT's grey value just behind it, unlit; it measures no
//      distance to a focus, so its distance importances are 0 (the hotspot clears it).
#version 450 core

#include "lib/shading.glsl"
#include "lib/fields.glsl"
#include "lib/layers.glsl"

const int kImportanceCurvature = CV_IMPORTANCE_CURVATURE;  // render::ImportanceMode
const int kImportanceDistance = CV_IMPORTANCE_DISTANCE;
const int kImportanceViewDistance = CV_IMPORTANCE_VIEW_DISTANCE;
const int kImportance = CV_IMPORTANCE;
const int kShader[kMaxLayers] = int[kMaxLayers](CV_LAYER_SHADERS);

uniform sampler2DArray uPositions;
uniform sampler2DArray uNormals;
uniform sampler2DArray uCurvature;
uniform sampler2DArray uProximity;
uniform vec3 uAlbedo[kMaxLayers];
uniform float uAmbient;
uniform sampler2D uLutSkin;
uniform sampler2D uLutBone;
uniform vec3 uEye;
uniform vec3 uLight;  // LPS mm (render/Camera.h: lightPosition)
uniform float uDistanceScale;
uniform vec2 uCutWindowLevel;  // HU
layout(rgba32ui, binding = CV_IMAGE_SHADED) uniform writeonly uimage2DArray uShadedOut;

ivec2 gPixel;
vec4 gPosition[kMaxLayers];
float gFocusT = -1.0;  // the nearest focus hit

void fetchPosition(int i) {
    gPosition[i] = texelFetch(uPositions, ivec3(gPixel, i), 0);
    if (kLayerIsFocus[i] != 0 && isHit(gPosition[i]) && (gFocusT < 0.0 || gPosition[i].w < gFocusT))
        gFocusT = gPosition[i].w;
}

float importanceOf(int i, bool cut) {
    if (kImportance == kImportanceCurvature || kLayerKind[i] == kKindVolume)
        return texelFetch(uCurvature, ivec3(gPixel, i), 0).r;
    if (cut) return 0.0;
    if (kImportance == kImportanceDistance) {
        if (!kHasFocusSurface) return 1.0;
        float dn = texelFetch(uProximity, ivec3(gPixel, i), 0).r;
        if (dn >= 0.0) return dn / uDistanceScale;
        // No focus along -N within reach (a convex belly's normal runs past an organ beside it):
        // the focus this pixel sees, along the view, as view distance reads it (docs/RENDERING.md,
        // 6.4).
    }
    return gFocusT < 0.0 ? 1.0 : abs(gFocusT - gPosition[i].w) / uDistanceScale;
}

void shadeLayer(int i) {
    vec4 pos = gPosition[i];
    if (!isHit(pos)) {
        imageStore(uShadedOut, ivec3(gPixel, i), uvec4(floatBitsToUint(-1.0), 0u, 0u, 0u));
        return;
    }
    vec4 n = texelFetch(uNormals, ivec3(gPixel, i), 0);
    vec4 color;
    bool cut = (kLayerKind[i] == kKindSurface || kLayerKind[i] == kKindMesh) && n.w > 1.5;
    if (kLayerKind[i] == kKindVolume) {
        color = n;
    } else if (cut) {
        // Half a voxel behind the face, so that the sample is the tissue cut, not its edge.
        vec3 inward = normalize(pos.xyz - uEye);
        vec3 idx = lpsToFieldIndex(0, pos.xyz) + 0.5 * normalize(lpsDirToFieldIndex(0, inward));
        float hu = fieldAtIndex(0, idx);
        float grey = windowGrey(hu, uCutWindowLevel.x, uCutWindowLevel.y);
        color = vec4(vec3(grey), 1.0);
    } else {
        vec3 V = normalize(uEye - pos.xyz);
        vec3 L = normalize(uLight - pos.xyz);
        color = vec4(shadeSurface(kShader[i], uLutSkin, uLutBone, uAlbedo[i], uAmbient, n.xyz, V, L), 1.0);
    }
    imageStore(uShadedOut, ivec3(gPixel, i),
               uvec4(floatBitsToUint(pos.w), packHalf2x16(color.rg), packHalf2x16(color.ba),
                     floatBitsToUint(importanceOf(i, cut))));
}

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(fetchPosition)
    CV_EACH_LAYER(shadeLayer)
}
