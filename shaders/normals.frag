// Stage 1, normals: per surface layer, the outward normal at its stored hit from central
// differences in that layer's field (SPEC.md section 2).
// In:  uPositions (array layer per layer: LPS mm, t; t < 0 on a miss), the fields, the camera eye.
// Out: uNormalsOut layer i = (unit normal in LPS facing the eye, 1) on a hit, 0 on a miss, for
//      surface layers; other layers are left as they are.
#version 450 core

#include "lib/fields.glsl"
#include "lib/layers.glsl"

uniform sampler2DArray uPositions;
uniform vec3 uEye;
layout(rgba16f, binding = 1) uniform writeonly image2DArray uNormalsOut;

ivec2 gPixel;

void normalOf(int i) {
    if (kLayerKind[i] != kKindSurface) return;
    vec4 pos = texelFetch(uPositions, ivec3(gPixel, i), 0);
    vec4 n = vec4(0.0);
    if (isHit(pos)) {
        int f = kLayerField[i];
        n = vec4(surfaceNormal(f, lpsToFieldIndex(f, pos.xyz), normalize(uEye - pos.xyz)), 1.0);
    }
    imageStore(uNormalsOut, ivec3(gPixel, i), n);
}

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(normalOf)
}
