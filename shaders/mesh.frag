// Mesh layers rasterised into the same targets as the ray-cast layers (paper Fig. 13).
// In:  vPosition, vNormal (LPS), the eye (LPS).
// Out: location 0 = (LPS mm, t = distance from the eye in mm); location 1 = (unit normal facing
//      the eye, 1). The nearest fragment wins by the depth test. What the crop box and the clip
//      planes cut away is discarded. Where the nearest fragment left is the inside of a closed
//      mesh (a back face), the ray came in through a cut: it writes the cap instead, the point
//      where the ray enters what is kept, with the cut's normal and w = 2 (a cut face).
#version 450 core

#include "lib/clip.glsl"

in vec3 vPosition;
in vec3 vNormal;

uniform vec3 uEye;
uniform float uOutward;  // turns vNormal out of the mesh (+1 or -1); 0: an open mesh, no caps

layout(location = 0) out vec4 oPosition;
layout(location = 1) out vec4 oNormal;

void main() {
    if (!insideCut(vPosition)) discard;
    vec3 V = normalize(uEye - vPosition);
    vec3 N = length(vNormal) > 0.0 ? normalize(vNormal) : V;
    if (uOutward != 0.0 && dot(uOutward * N, V) < 0.0) {
        vec3 dir = -V, entry = V;
        float t0 = 0.0, t1 = 1e30;
        cutSpan(uEye, dir, t0, t1, entry);
        if (t0 > 0.0) {  // else the eye itself is inside the mesh: no cap
            oPosition = vec4(uEye + t0 * dir, t0);
            oNormal = vec4(dot(entry, V) < 0.0 ? -entry : entry, 2.0);
            return;
        }
    }
    if (dot(N, V) < 0.0) N = -N;
    oPosition = vec4(vPosition, length(vPosition - uEye));
    oNormal = vec4(N, 1.0);
}
