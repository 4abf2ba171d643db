// The intermediate images of one layer, shown instead of the composite (paper Fig. 7).
// In:  uPositions, uNormals, uCurvature, uShaded (its importance) of layer uDebugLayer;
//      uDebugView: 1 positions, 2 normals (a volume layer: its colour), 3 curvature, 4 importance.
// Out: oColor, opaque; the background where the layer has no hit.
#version 450 core

#include "lib/shading.glsl"
#include "lib/layers.glsl"

uniform sampler2DArray uPositions;
uniform sampler2DArray uNormals;
uniform sampler2DArray uCurvature;
uniform usampler2DArray uShaded;
uniform int uDebugView;
uniform int uDebugLayer;
uniform vec4 uBackground;

layout(location = 0) out vec4 oColor;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int i = clamp(uDebugLayer, 0, max(kLayerCount - 1, 0));
    vec4 pos = texelFetch(uPositions, ivec3(p, i), 0);
    if (!isHit(pos)) {
        oColor = uBackground;
        return;
    }
    vec4 n = texelFetch(uNormals, ivec3(p, i), 0);
    if (uDebugView == 1) oColor = vec4(fract(pos.xyz / 100.0), 1.0);
    else if (uDebugView == 2) oColor = kLayerKind[i] == kKindVolume ? vec4(n.rgb, 1.0) : vec4(0.5 * n.xyz + 0.5, 1.0);
    else if (uDebugView == 3) oColor = vec4(vec3(saturate(texelFetch(uCurvature, ivec3(p, i), 0).r)), 1.0);
    else oColor = vec4(vec3(saturate(uintBitsToFloat(texelFetch(uShaded, ivec3(p, i), 0).w))), 1.0);
}
