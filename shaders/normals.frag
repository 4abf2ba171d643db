// Stage 1, normals: per surface layer, the outward normal at its stored hit from central
// differences in that layer's field (SPEC.md section 2).
// In:  uPositions (array layer per layer: LPS mm, t; t < 0 on a miss), the fields, the camera,
//      the crop box and clip planes.
// Out: uNormalsOut layer i = (unit normal in LPS facing the eye, 1) on a hit, 0 on a miss, for
//      surface layers; other layers are left as they are. On a cut face (lib/span.glsl) the
//      normal is the cut's, facing the eye, and w = 2.
#version 450 core

#include "lib/fields.glsl"
#include "lib/clip.glsl"
#include "lib/span.glsl"
#include "lib/layers.glsl"
#include "lib/camera.glsl"

in vec2 vUv;

uniform sampler2DArray uPositions;
layout(rgba16f, binding = 1) uniform writeonly image2DArray uNormalsOut;

ivec2 gPixel;

void normalOf(int i) {
    if (kLayerKind[i] != kKindSurface) return;
    vec4 pos = texelFetch(uPositions, ivec3(gPixel, i), 0);
    vec4 n = vec4(0.0);
    if (isHit(pos)) {
        int f = kLayerField[i];
        vec3 V = normalize(uEye - pos.xyz);
        RaySpan span = raySpan(uEye, rayDirection(vUv));  // the extraction's very ray
        n = onCutFace(span, pos.w) ? vec4(dot(span.entry, V) < 0.0 ? -span.entry : span.entry, 2.0)
                                   : vec4(surfaceNormal(f, lpsToFieldIndex(f, pos.xyz), V), 1.0);
    }
    imageStore(uNormalsOut, ivec3(gPixel, i), n);
}

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(normalOf)
}
