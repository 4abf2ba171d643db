// Stage 1, proximity (distance importance and the proximity readout): from each context surface
// layer's stored hit, march into the context along -N until the focus layer's surface is reached.
// In:  uPositions, uNormals (array layer per layer), the fields; the focus surface layer
//      kFocusSurface (its field and iso-value); uMaxDistance (mm); uStepMm.
// Out: uProximityOut layer i = distance in mm from layer i's hit to the focus surface along -N, or -1 where
//      none is met within uMaxDistance or layer i is not a context surface with a hit.
#version 450 core

#include "lib/fields.glsl"
#include "lib/layers.glsl"

uniform sampler2DArray uPositions;
uniform sampler2DArray uNormals;
uniform float uMaxDistance;
uniform float uStepMm;
layout(r32f, binding = 3) uniform writeonly image2DArray uProximityOut;

float marchToFocus(vec3 P, vec3 N) {
    const int f = kLayerField[kFocusSurface];
    float iso = uLayerIso[kFocusSurface];
    vec3 o = lpsToFieldIndex(f, P);
    vec3 d = lpsDirToFieldIndex(f, -N);
    vec3 hi = uFieldDims[f] - 0.5;
    float tPrev = 0.0;
    for (float t = uStepMm; t <= uMaxDistance + 0.5 * uStepMm; t += uStepMm) {
        vec3 idx = o + t * d;
        if (any(lessThan(idx, vec3(-0.5))) || any(greaterThan(idx, hi))) return -1.0;
        if (fieldAtIndex(f, idx) >= iso) {
            float a = tPrev, b = t;
            for (int n = 0; n < 6; ++n) {
                float m = 0.5 * (a + b);
                if (fieldAtIndex(f, o + m * d) >= iso) b = m; else a = m;
            }
            return b;
        }
        tPrev = t;
    }
    return -1.0;
}

ivec2 gPixel;

void proximityOf(int i) {
    float dist = -1.0;
    if (kHasFocusSurface && kLayerIsFocus[i] == 0 && kLayerKind[i] != kKindVolume) {
        vec4 pos = texelFetch(uPositions, ivec3(gPixel, i), 0);
        if (isHit(pos)) dist = marchToFocus(pos.xyz, texelFetch(uNormals, ivec3(gPixel, i), 0).xyz);
    }
    imageStore(uProximityOut, ivec3(gPixel, i), vec4(dist));
}

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(proximityOf)
}
