// Stage 1, curvature: image-space umbrella curvature of every layer's stored normals.
// In:  uNormal[i], the normal targets of the extraction pass (xyz LPS unit normal, w hit flag).
// Out: oCurvature[i] = kappa at this texel (0 where layer i has no hit).
#version 450 core

#include "lib/curvature.glsl"

const int kMaxLayers = 4;

uniform int uLayerCount;
uniform sampler2D uNormal[kMaxLayers];

layout(location = 0) out float oCurvature[kMaxLayers];

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    float k[kMaxLayers];
    for (int i = 0; i < kMaxLayers; ++i) {
        k[i] = 0.0;
        if (i < uLayerCount && texelFetch(uNormal[i], p, 0).w > 0.5)
            k[i] = umbrellaCurvature(uNormal[i], p);
    }
    for (int i = 0; i < kMaxLayers; ++i) oCurvature[i] = k[i];
}
