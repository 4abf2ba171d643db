// Stage 1, layer extraction: one ray-march per pixel finds every iso-surface layer, front to back.
// In:  the volume (lib/volume.glsl), the camera (lib/camera.glsl), uIso[i] per layer (HU), the
//      sampling step in voxels.
// Out: oPosition[i] = (LPS mm of the first hit of layer i, ray distance t in mm), 0 on a miss;
//      oNormal[i]   = (outward unit normal in LPS facing the eye, 1) on a hit, 0 on a miss.
// Layer i's search starts at layer i-1's hit (SPEC.md section 2): the first sample at or above its
// iso-value after that point, refined by bisection.
#version 450 core

#include "lib/volume.glsl"
#include "lib/camera.glsl"

const int kMaxLayers = 4;

in vec2 vUv;

uniform int uLayerCount;
uniform float uIso[kMaxLayers];
uniform float uStepVoxels;

layout(location = 0) out vec4 oPosition[kMaxLayers];
layout(location = 4) out vec4 oNormal[kMaxLayers];

// Entry and exit distances (mm along the ray) through the voxel-centre hull [0, dims-1].
vec2 intersectHull(vec3 o, vec3 d) {
    vec3 safe = mix(d, vec3(1e-12), lessThan(abs(d), vec3(1e-12)));
    vec3 inv = 1.0 / safe;
    vec3 t0 = (vec3(0.0) - o) * inv;
    vec3 t1 = (uDims - 1.0 - o) * inv;
    vec3 tmin = min(t0, t1);
    vec3 tmax = max(t0, t1);
    return vec2(max(max(tmin.x, tmin.y), max(tmin.z, 0.0)), min(min(tmax.x, tmax.y), tmax.z));
}

void main() {
    vec3 dir = rayDirection(vUv);
    vec3 o = (uLpsToIndex * vec4(uEye, 1.0)).xyz;
    vec3 d = mat3(uLpsToIndex) * dir;  // index units per mm
    vec2 span = intersectHull(o, d);

    vec4 positions[kMaxLayers];
    vec4 normals[kMaxLayers];
    for (int i = 0; i < kMaxLayers; ++i) {
        positions[i] = vec4(0.0);
        normals[i] = vec4(0.0);
    }

    if (span.x <= span.y && uLayerCount > 0) {
        float dt = uStepVoxels / max(max(abs(d.x), abs(d.y)), abs(d.z));
        int layer = 0;
        float tPrev = span.x;  // last point known to lie below the current layer's iso-value
        float t = span.x;
        float v = huAtIndex(o + t * d);
        while (layer < uLayerCount) {
            if (v >= uIso[layer]) {
                float a = tPrev, b = t;
                for (int n = 0; n < 6 && b > a; ++n) {
                    float m = 0.5 * (a + b);
                    if (huAtIndex(o + m * d) >= uIso[layer]) b = m; else a = m;
                }
                vec3 idx = o + b * d;
                positions[layer] = vec4(uEye + b * dir, b);
                normals[layer] = vec4(surfaceNormal(idx, -dir), 1.0);
                tPrev = b;
                ++layer;
                continue;  // the next layer may already be reached at this sample
            }
            if (t >= span.y) break;
            tPrev = t;
            t = min(t + dt, span.y);
            v = huAtIndex(o + t * d);
        }
    }

    for (int i = 0; i < kMaxLayers; ++i) {
        oPosition[i] = positions[i];
        oNormal[i] = normals[i];
    }
}
