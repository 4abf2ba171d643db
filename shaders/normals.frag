// Stage 1, normals: per surface layer, the outward normal at its stored hit from central
// differences in that layer's field (SPEC.md section 2).
// In:  uPositions (array layer per layer: LPS mm, t; t < 0 on a miss), the fields, the camera eye.
// Out: location uNormalOut[i] = (unit normal in LPS facing the eye, 1) on a hit, 0 on a miss.
#version 450 core

#include "lib/fields.glsl"
#include "lib/layers.glsl"

const int kMaxOutputs = 8;

uniform sampler2DArray uPositions;
uniform vec3 uEye;
uniform int uNormalOut[kMaxLayers];  // -1 for layers this pass does not write

layout(location = 0) out vec4 oNormal[kMaxOutputs];

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 outs[kMaxOutputs];
    for (int k = 0; k < kMaxOutputs; ++k) outs[k] = vec4(0.0);
    for (int i = 0; i < uLayerCount; ++i) {
        if (uNormalOut[i] < 0) continue;
        vec4 pos = texelFetch(uPositions, ivec3(p, i), 0);
        if (!isHit(pos)) continue;
        int f = uLayerField[i];
        outs[uNormalOut[i]] = vec4(surfaceNormal(f, lpsToFieldIndex(f, pos.xyz), normalize(uEye - pos.xyz)), 1.0);
    }
    for (int k = 0; k < kMaxOutputs; ++k) oNormal[k] = outs[k];
}
