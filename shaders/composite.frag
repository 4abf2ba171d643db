// Stage 2, compositing (every frame; cost depends on pixels and layers only, never the volume).
// In:  per layer i: uPosition[i] (LPS mm, t), uNormal[i] (LPS unit normal, hit), uCurvature[i],
//      uProximity[i] (mm along -N to the focus, -1 none); the focus point uFocusPoint (LPS mm),
//      radius uRadius (mm), context weight, importance mode, distance scale (mm), border strength;
//      per-layer role, shader and albedo; the skin and bone LUTs.
// Out: oColor, premultiplied RGBA: background, then the nearest focus hit (opaque), then each
//      context layer from farthest to nearest with alpha = saturate(max(|C-P|/s, w I)).
// uDebugView > 0 shows one intermediate texture of layer uDebugLayer instead (paper Fig. 7).
#version 450 core

#include "lib/shading.glsl"
#include "lib/importance.glsl"

const int kMaxLayers = 4;
const int kImportanceCurvature = 0;
const int kImportanceDistance = 1;
const int kImportanceViewDistance = 2;

uniform int uLayerCount;
uniform sampler2D uPosition[kMaxLayers];
uniform sampler2D uNormal[kMaxLayers];
uniform sampler2D uCurvature[kMaxLayers];
uniform sampler2D uProximity[kMaxLayers];
uniform int uIsFocus[kMaxLayers];
uniform int uShader[kMaxLayers];
uniform vec3 uAlbedo[kMaxLayers];
uniform float uAmbient;
uniform sampler2D uLutSkin;
uniform sampler2D uLutBone;

uniform vec3 uEye;
uniform vec3 uLightOffset;  // LPS mm from the eye; 0 puts the light at the camera
uniform int uHasFocusPoint;
uniform vec3 uFocusPoint;
uniform float uRadius;
uniform float uContextWeight;
uniform int uImportance;
uniform float uDistanceScale;
uniform float uBorder;
uniform vec4 uBackground;
uniform int uDebugView;   // 0 off, 1 positions, 2 normals, 3 curvature, 4 importance
uniform int uDebugLayer;

layout(location = 0) out vec4 oColor;

vec3 shadeLayer(int i, vec3 P, vec3 N) {
    vec3 V = normalize(uEye - P);
    vec3 L = normalize(uEye + uLightOffset - P);
    return shadeSurface(uShader[i], uLutSkin, uLutBone, uAlbedo[i], uAmbient, N, V, L);
}

float importanceAt(int i, ivec2 p, float tContext, float tFocus) {
    if (uImportance == kImportanceCurvature) return texelFetch(uCurvature[i], p, 0).r;
    if (uImportance == kImportanceDistance) {
        float dn = texelFetch(uProximity[i], p, 0).r;
        return dn < 0.0 ? 1.0 : dn / uDistanceScale;
    }
    return tFocus < 0.0 ? 1.0 : abs(tFocus - tContext) / uDistanceScale;
}

vec4 debugColor(ivec2 p, float tFocus) {
    int i = clamp(uDebugLayer, 0, max(uLayerCount - 1, 0));
    vec4 pos = texelFetch(uPosition[i], p, 0);
    vec4 n = texelFetch(uNormal[i], p, 0);
    if (n.w < 0.5) return uBackground;
    if (uDebugView == 1) return vec4(fract(pos.xyz / 100.0), 1.0);
    if (uDebugView == 2) return vec4(0.5 * n.xyz + 0.5, 1.0);
    if (uDebugView == 3) return vec4(vec3(saturate(texelFetch(uCurvature[i], p, 0).r)), 1.0);
    return vec4(vec3(saturate(importanceAt(i, p, pos.w, tFocus))), 1.0);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);

    // The nearest focus hit under this pixel.
    int focus = -1;
    float tFocus = -1.0;
    for (int i = 0; i < kMaxLayers; ++i) {
        if (i >= uLayerCount || uIsFocus[i] == 0) continue;
        vec4 pos = texelFetch(uPosition[i], p, 0);
        if (texelFetch(uNormal[i], p, 0).w > 0.5 && (focus < 0 || pos.w < tFocus)) {
            focus = i;
            tFocus = pos.w;
        }
    }

    if (uDebugView > 0) {
        oColor = debugColor(p, tFocus);
        return;
    }

    vec4 acc = uBackground;
    if (focus >= 0) {
        vec3 P = texelFetch(uPosition[focus], p, 0).xyz;
        acc = vec4(shadeLayer(focus, P, texelFetch(uNormal[focus], p, 0).xyz), 1.0);
    }

    for (int i = kMaxLayers - 1; i >= 0; --i) {
        if (i >= uLayerCount || uIsFocus[i] != 0) continue;
        vec4 n = texelFetch(uNormal[i], p, 0);
        if (n.w < 0.5) continue;
        vec4 pos = texelFetch(uPosition[i], p, 0);
        vec3 c = shadeLayer(i, pos.xyz, n.xyz);
        float alpha = 1.0;
        if (uHasFocusPoint != 0) {
            float I = importanceAt(i, p, pos.w, tFocus);
            alpha = contextAlpha(pos.xyz, uFocusPoint, uRadius, uContextWeight, I);
            c *= borderScale(pos.xyz, uFocusPoint, uRadius, uBorder);
        }
        acc = alpha * vec4(c, 1.0) + (1.0 - alpha) * acc;
    }
    oColor = acc;
}
