// Stage 2, compositing (every frame; its cost depends on pixels and layers only, never the volume).
// In:  per layer i (array layer i): uPositions (LPS mm, t; t < 0 on a miss), uNormals (unit normal,
//      or a volume layer's premultiplied colour), uCurvature, uProximity (mm along -N, -1 none);
//      the focus point uFocusPoint (LPS mm), radius uRadius (mm), context weight, importance
//      mode, distance scale (mm), border strength; per-layer shader and albedo; the LUTs.
// Out: oColor, premultiplied RGBA: background, then the nearest focus hit (opaque), then every
//      context hit from farthest to nearest with alpha = saturate(max(|C-P|/s, w I)); a volume
//      layer's own alpha is scaled by the same factor.
// uDebugView > 0 shows one intermediate texture of layer uDebugLayer instead (paper Fig. 7).
#version 450 core

#include "lib/shading.glsl"
#include "lib/importance.glsl"
#include "lib/layers.glsl"

const int kImportanceCurvature = 0;
const int kImportanceDistance = 1;
const int kImportanceViewDistance = 2;

uniform sampler2DArray uPositions;
uniform sampler2DArray uNormals;
uniform sampler2DArray uCurvature;
uniform sampler2DArray uProximity;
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
    if (uImportance == kImportanceCurvature || uLayerKind[i] == kKindVolume)
        return texelFetch(uCurvature, ivec3(p, i), 0).r;
    if (uImportance == kImportanceDistance) {
        float dn = texelFetch(uProximity, ivec3(p, i), 0).r;
        return dn < 0.0 ? 1.0 : dn / uDistanceScale;
    }
    return tFocus < 0.0 ? 1.0 : abs(tFocus - tContext) / uDistanceScale;
}

vec4 debugColor(ivec2 p, float tFocus) {
    int i = clamp(uDebugLayer, 0, max(uLayerCount - 1, 0));
    vec4 pos = texelFetch(uPositions, ivec3(p, i), 0);
    if (!isHit(pos)) return uBackground;
    vec4 n = texelFetch(uNormals, ivec3(p, i), 0);
    if (uDebugView == 1) return vec4(fract(pos.xyz / 100.0), 1.0);
    if (uDebugView == 2) return uLayerKind[i] == kKindVolume ? vec4(n.rgb, 1.0) : vec4(0.5 * n.xyz + 0.5, 1.0);
    if (uDebugView == 3) return vec4(vec3(saturate(texelFetch(uCurvature, ivec3(p, i), 0).r)), 1.0);
    return vec4(vec3(saturate(importanceAt(i, p, pos.w, tFocus))), 1.0);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);

    // The nearest focus hit, and the context hits sorted far to near.
    int focus = -1;
    float tFocus = -1.0;
    int order[kMaxLayers];
    float depth[kMaxLayers];
    int contexts = 0;
    for (int i = 0; i < uLayerCount; ++i) {
        vec4 pos = texelFetch(uPositions, ivec3(p, i), 0);
        if (!isHit(pos)) continue;
        if (uLayerIsFocus[i] != 0) {
            if (focus < 0 || pos.w < tFocus) {
                focus = i;
                tFocus = pos.w;
            }
            continue;
        }
        int k = contexts++;
        while (k > 0 && depth[k - 1] < pos.w) {  // insertion sort, farthest first
            order[k] = order[k - 1];
            depth[k] = depth[k - 1];
            --k;
        }
        order[k] = i;
        depth[k] = pos.w;
    }

    if (uDebugView > 0) {
        oColor = debugColor(p, tFocus);
        return;
    }

    vec4 acc = uBackground;
    if (focus >= 0) {
        vec3 P = texelFetch(uPositions, ivec3(p, focus), 0).xyz;
        acc = vec4(shadeLayer(focus, P, texelFetch(uNormals, ivec3(p, focus), 0).xyz), 1.0);
    }

    for (int k = 0; k < contexts; ++k) {
        int i = order[k];
        vec4 pos = texelFetch(uPositions, ivec3(p, i), 0);
        vec4 n = texelFetch(uNormals, ivec3(p, i), 0);
        float alpha = 1.0;
        float border = 1.0;
        if (uHasFocusPoint != 0) {
            alpha = contextAlpha(pos.xyz, uFocusPoint, uRadius, uContextWeight, importanceAt(i, p, pos.w, tFocus));
            border = borderScale(pos.xyz, uFocusPoint, uRadius, uBorder);
        }
        if (uLayerKind[i] == kKindVolume) {
            acc = alpha * vec4(n.rgb * border, n.a) + (1.0 - alpha * n.a) * acc;
        } else {
            acc = alpha * vec4(shadeLayer(i, pos.xyz, n.xyz) * border, 1.0) + (1.0 - alpha) * acc;
        }
    }
    oColor = acc;
}
