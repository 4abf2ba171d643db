// Stage 1, proximity (distance importance and the proximity readout): from each context surface
// layer's stored hit, march into the context along -N until the first focus surface is reached,
// whichever focus layer it belongs to (every ray-cast focus surface and every mesh focus with a
// field counts, in any order).
// In:  uPositions, uNormals (array layer per layer; normal w = 2 on a cut face), the fields, the
//      focus surface layers (their fields and iso-values), uMaxDistance (mm), uStepMm, the crop
//      box and clip planes (what they cut away holds no focus).
// Out: uProximityOut layer i = distance in mm from layer i's hit to the nearest focus surface along
//      -N, or -1 where none is met within uMaxDistance, inside the CT and the cut, or layer i is
//      not a context surface with a hit, or its hit is on a cut face.
#version 450 core

#include "lib/fields.glsl"
#include "lib/clip.glsl"
#include "lib/layers.glsl"

uniform sampler2DArray uPositions;
uniform sampler2DArray uNormals;
uniform float uMaxDistance;
uniform float uStepMm;
layout(r32f, binding = CV_IMAGE_PROXIMITY) uniform writeonly image2DArray uProximityOut;

bool gInFocus;
vec3 gAt;  // LPS mm

// A mesh focus counts through its field (seg::meshIndicator, slot > 0), as a segment does.
void focusSurfaceAt(int i) {
    if (kLayerIsFocus[i] == 0 || kLayerKind[i] == kKindVolume) return;
    if (kLayerKind[i] == kKindMesh && kLayerField[i] == 0) return;
    int f = kLayerField[i];
    gInFocus = gInFocus || fieldAtIndex(f, lpsToFieldIndex(f, gAt)) >= uLayerIso[i];
}

// Whether P (LPS mm) lies inside any focus surface.
bool inAnyFocus(vec3 P) {
    gInFocus = false;
    gAt = P;
    CV_EACH_LAYER(focusSurfaceAt)
    return gInFocus;
}

float marchToFocus(vec3 P, vec3 N) {
    vec3 hi = uFieldDims[0] - 0.5;
    float tPrev = 0.0;
    for (float t = uStepMm; t <= uMaxDistance + 0.5 * uStepMm; t += uStepMm) {
        vec3 Q = P - t * N;
        vec3 idx = lpsToFieldIndex(0, Q);
        if (any(lessThan(idx, vec3(-0.5))) || any(greaterThan(idx, hi)) || !insideCut(Q)) return -1.0;
        if (inAnyFocus(Q)) {
            float a = tPrev, b = t;
            for (int n = 0; n < 6; ++n) {
                float m = 0.5 * (a + b);
                if (inAnyFocus(P - m * N)) b = m; else a = m;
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
        vec4 n = texelFetch(uNormals, ivec3(gPixel, i), 0);
        if (isHit(pos) && n.w < 1.5) dist = marchToFocus(pos.xyz, n.xyz);
    }
    imageStore(uProximityOut, ivec3(gPixel, i), vec4(dist));
}

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(proximityOf)
}
