// Stage 1, normals: per surface layer, the outward normal at its stored hit from central
// differences in that layer's field (docs/RENDERING.md, 4.1).
// In:  uPositions (array layer per layer: LPS mm, t; t < 0 on a miss), the fields, the camera,
//      the crop box and clip planes.
// Out: uNormalsOut layer i = (unit normal in LPS facing the eye, 1) on a hit, 0 on a miss, for
//      surface layers; other layers are left as they are. On a cut face (lib/span.glsl) the
//      normal is the cut's, facing the eye, and w = 2.
// With CV_SMOOTH_CT (coarse CT: Grid::hasThickSlices) the normals of the CT's iso-surfaces come
// from the CT's smooth reconstruction, the cubic B-spline of its prefiltered copy (uSmoothCt,
// lib/fields.glsl): the slices' terraces and the rings of the grid's iso-contours leave the
// shading and the curvature; the hits stay where the march found them (docs/RENDERING.md, 4.2).
// (Moving the hits onto that reconstruction's surface too cost 40 % more of a camera frame and
// changed the belly's high-pass RMS by nothing: 1.39 against 1.36 of 255.)
#version 450 core

#include "lib/fields.glsl"
#include "lib/clip.glsl"
#include "lib/span.glsl"
#include "lib/layers.glsl"
#include "lib/camera.glsl"

uniform sampler2DArray uPositions;
layout(rgba16f, binding = CV_IMAGE_NORMALS) uniform writeonly image2DArray uNormalsOut;

ivec2 gPixel;
vec3 gDir;
RaySpan gSpan;

vec4 cutNormal(float t, vec3 V) {
    vec3 n = cutFaceNormal(gSpan, t);
    return vec4(dot(n, V) < 0.0 ? -n : n, 2.0);
}

void normalOf(int i) {
    if (kLayerKind[i] != kKindSurface) return;
#if CV_SMOOTH_CT
    if (kLayerField[i] == 0) return;  // smoothCtLayers
#endif
    vec4 pos = texelFetch(uPositions, ivec3(gPixel, i), 0);
    vec4 n = vec4(0.0);
    if (isHit(pos)) {
        int f = kLayerField[i];
        vec3 V = normalize(uEye - pos.xyz);
        n = onCutFace(gSpan, pos.w) ? cutNormal(pos.w, V) : vec4(surfaceNormal(f, lpsToFieldIndex(f, pos.xyz), V, false), 1.0);
    }
    imageStore(uNormalsOut, ivec3(gPixel, i), n);
}

#if CV_SMOOTH_CT
// The CT's layers in one loop, not through CV_EACH_LAYER: the B-spline code is compiled once
// instead of once per layer (inlined per layer, a dozen layers took LLVM minutes to compile).
void smoothCtLayers() {
    for (int i = 0; i < kLayerCount; ++i) {
        if (kLayerKind[i] != kKindSurface || kLayerField[i] != 0) continue;
        vec4 pos = texelFetch(uPositions, ivec3(gPixel, i), 0);
        vec4 n = vec4(0.0);
        if (isHit(pos)) {
            vec3 V = normalize(uEye - pos.xyz);
            n = onCutFace(gSpan, pos.w) ? cutNormal(pos.w, V) : vec4(surfaceNormal(0, lpsToFieldIndex(0, pos.xyz), V, true), 1.0);
        }
        imageStore(uNormalsOut, ivec3(gPixel, i), n);
    }
}
#endif

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    gDir = rayDirection(imageUv());
    gSpan = raySpan(uEye, gDir);  // the extraction's very ray
    CV_EACH_LAYER(normalOf)
#if CV_SMOOTH_CT
    smoothCtLayers();
#endif
}
