// Mesh layers rasterised into the same targets as the ray-cast layers (paper Fig. 13).
// In:  vPosition, vNormal (LPS), the eye (LPS).
// Out: location 0 = (LPS mm, t = distance from the eye in mm); location 1 = (unit normal facing
//      the eye, 1). The nearest fragment wins by the depth test. What the crop box and the clip
//      planes cut away is discarded.
#version 450 core

#include "lib/clip.glsl"

in vec3 vPosition;
in vec3 vNormal;

uniform vec3 uEye;

layout(location = 0) out vec4 oPosition;
layout(location = 1) out vec4 oNormal;

void main() {
    if (!insideCut(vPosition)) discard;
    vec3 V = normalize(uEye - vPosition);
    vec3 N = length(vNormal) > 0.0 ? normalize(vNormal) : V;
    if (dot(N, V) < 0.0) N = -N;
    oPosition = vec4(vPosition, length(vPosition - uEye));
    oNormal = vec4(N, 1.0);
}
