// Stage 1, proximity (for distance importance and the proximity readout): from each context
// layer's stored hit, march into the context along -N until the focus iso-value is reached.
// In:  uPosition[i], uNormal[i] of the extraction pass (LPS mm, LPS unit normals); the volume;
//      uFocusIso (HU); uMaxDistance (mm); uStepMm.
// Out: oDistance[i] = distance in mm from the context hit to the focus surface along -N, or -1
//      where none is met within uMaxDistance or layer i is not a context layer with a hit.
#version 450 core

#include "lib/volume.glsl"

const int kMaxLayers = 4;

uniform int uLayerCount;
uniform int uIsContext[kMaxLayers];
uniform sampler2D uPosition[kMaxLayers];
uniform sampler2D uNormal[kMaxLayers];
uniform float uFocusIso;
uniform float uMaxDistance;
uniform float uStepMm;

layout(location = 0) out float oDistance[kMaxLayers];

float marchToFocus(vec3 P, vec3 N) {
    vec3 o = (uLpsToIndex * vec4(P, 1.0)).xyz;
    vec3 d = mat3(uLpsToIndex) * (-N);
    float tPrev = 0.0;
    for (float t = uStepMm; t <= uMaxDistance + 0.5 * uStepMm; t += uStepMm) {
        vec3 idx = o + t * d;
        if (any(lessThan(idx, vec3(-0.5))) || any(greaterThan(idx, uDims - 0.5))) return -1.0;
        if (huAtIndex(idx) >= uFocusIso) {
            float a = tPrev, b = t;
            for (int n = 0; n < 6; ++n) {
                float m = 0.5 * (a + b);
                if (huAtIndex(o + m * d) >= uFocusIso) b = m; else a = m;
            }
            return b;
        }
        tPrev = t;
    }
    return -1.0;
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    float dist[kMaxLayers];
    for (int i = 0; i < kMaxLayers; ++i) {
        dist[i] = -1.0;
        if (i < uLayerCount && uIsContext[i] != 0) {
            vec4 n = texelFetch(uNormal[i], p, 0);
            if (n.w > 0.5) dist[i] = marchToFocus(texelFetch(uPosition[i], p, 0).xyz, n.xyz);
        }
    }
    for (int i = 0; i < kMaxLayers; ++i) oDistance[i] = dist[i];
}
