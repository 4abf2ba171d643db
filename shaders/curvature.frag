// Stage 1, curvature: image-space umbrella curvature of every layer's stored normals (or, for
// volume layers, of their colour).
// In:  uNormals, one array layer per layer (xyz LPS unit normal or colour, w > 0 on a hit).
// Out: location i = kappa of layer i at this texel (0 where it has no hit).
#version 450 core

#include "lib/curvature.glsl"
#include "lib/layers.glsl"

uniform sampler2DArray uNormals;

layout(location = 0) out float oCurvature[kMaxLayers];

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    float k[kMaxLayers];
    for (int i = 0; i < kMaxLayers; ++i) {
        k[i] = 0.0;
        if (i < uLayerCount && texelFetch(uNormals, ivec3(p, i), 0).w > 0.0)
            k[i] = umbrellaCurvature(uNormals, p, i);
    }
    for (int i = 0; i < kMaxLayers; ++i) oCurvature[i] = k[i];
}
