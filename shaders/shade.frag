// Stage 1, shading: everything about a layer's pixel that does not depend on the hotspot, so that
// moving the hotspot only blends (composite.frag).
// In:  per layer i (array layer i): uPositions (LPS mm, t; t < 0 on a miss), uNormals (unit normal,
//      or a volume layer's premultiplied colour), uCurvature, uProximity (mm along -N, -1 none);
//      per-layer shader (CV_LAYER_SHADERS) and albedo, ambient, light, the LUTs; the importance
//      measure (CV_IMPORTANCE) and its distance scale (mm).
// Out: uShadedOut layer i = (t as float bits, colour rg and ba as two half pairs, importance I as
//      float bits): the shaded surface colour with alpha 1, or a volume layer's premultiplied
//      colour; I of SPEC.md section 2 (1 where undefined). t < 0 where layer i has no hit.
#version 450 core

#include "lib/shading.glsl"
#include "lib/layers.glsl"

const int kImportanceCurvature = 0;
const int kImportanceDistance = 1;
const int kImportanceViewDistance = 2;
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
uniform vec3 uLightOffset;  // LPS mm from the eye; 0 puts the light at the camera
uniform float uDistanceScale;
layout(rgba32ui, binding = 4) uniform writeonly uimage2DArray uShadedOut;

ivec2 gPixel;
vec4 gPosition[kMaxLayers];
float gFocusT = -1.0;  // the nearest focus hit

void fetchPosition(int i) {
    gPosition[i] = texelFetch(uPositions, ivec3(gPixel, i), 0);
    if (kLayerIsFocus[i] != 0 && isHit(gPosition[i]) && (gFocusT < 0.0 || gPosition[i].w < gFocusT))
        gFocusT = gPosition[i].w;
}

float importanceOf(int i) {
    if (kImportance == kImportanceCurvature || kLayerKind[i] == kKindVolume)
        return texelFetch(uCurvature, ivec3(gPixel, i), 0).r;
    if (kImportance == kImportanceDistance) {
        if (!kHasFocusSurface) return 1.0;
        float dn = texelFetch(uProximity, ivec3(gPixel, i), 0).r;
        return dn < 0.0 ? 1.0 : dn / uDistanceScale;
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
    if (kLayerKind[i] == kKindVolume) {
        color = n;
    } else {
        vec3 V = normalize(uEye - pos.xyz);
        vec3 L = normalize(uEye + uLightOffset - pos.xyz);
        color = vec4(shadeSurface(kShader[i], uLutSkin, uLutBone, uAlbedo[i], uAmbient, n.xyz, V, L), 1.0);
    }
    imageStore(uShadedOut, ivec3(gPixel, i),
               uvec4(floatBitsToUint(pos.w), packHalf2x16(color.rg), packHalf2x16(color.ba),
                     floatBitsToUint(importanceOf(i))));
}

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(fetchPosition)
    CV_EACH_LAYER(shadeLayer)
}
