// Stage 1, proximity (distance importance and the proximity readout): from each context surface
// layer's stored hit, march into the context along -N until the focus layer's surface is reached.
// In:  uPositions, uNormals (array layer per layer), the fields; uFocusLayer (its field and
//      iso-value); uMaxDistance (mm); uStepMm.
// Out: uProximityOut layer i = distance in mm from layer i's hit to the focus surface along -N, or -1 where
//      none is met within uMaxDistance or layer i is not a context surface with a hit.
#version 450 core

#include "lib/fields.glsl"
#include "lib/layers.glsl"

uniform sampler2DArray uPositions;
uniform sampler2DArray uNormals;
uniform int uFocusLayer;
uniform float uMaxDistance;
uniform float uStepMm;
layout(r32f, binding = 3) uniform writeonly image2DArray uProximityOut;

float marchToFocus(vec3 P, vec3 N) {
    int f = uLayerField[uFocusLayer];
    float iso = uLayerIso[uFocusLayer];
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

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    for (int i = 0; i < uLayerCount; ++i) {
        float dist = -1.0;
        vec4 pos = texelFetch(uPositions, ivec3(p, i), 0);
        if (uLayerIsFocus[i] == 0 && uLayerKind[i] != kKindVolume && isHit(pos))
            dist = marchToFocus(pos.xyz, texelFetch(uNormals, ivec3(p, i), 0).xyz);
        imageStore(uProximityOut, ivec3(p, i), vec4(dist));
    }
}
