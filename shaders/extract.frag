// Stage 1, layer extraction: one ray-march per pixel finds every iso-surface layer, front to back.
// In:  the volume (lib/volume.glsl), the camera (lib/camera.glsl), uIso[i] per layer (HU), the
//      sampling step in voxels.
// Out: oPosition[i] = (LPS mm of the first hit of layer i, ray distance t in mm), 0 on a miss;
//      oNormal[i]   = (outward unit normal in LPS facing the eye, 1) on a hit, 0 on a miss.
// Layer i's search starts at layer i-1's hit (SPEC.md section 2): the first sample at or above its
// iso-value after that point, refined by bisection. Empty space is skipped brick by brick: a brick
// whose highest HU (uBrickMax, over its voxels and a one-voxel apron) is below the iso-value being
// sought cannot hold a crossing, so the ray jumps to where it leaves the brick.
#version 450 core

#include "lib/volume.glsl"
#include "lib/camera.glsl"

const int kMaxLayers = 4;

in vec2 vUv;

uniform int uLayerCount;
uniform float uIso[kMaxLayers];
uniform float uStepVoxels;
uniform sampler3D uBrickMax;  // R32F, one texel per brick of kBrick^3 voxels
uniform int uSkipEmpty;

const float kBrick = 8.0;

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
            if (uSkipEmpty != 0) {
                // Bricks partition index space into cells [8b - 0.5, 8b + 7.5).
                vec3 idx = o + t * d;
                ivec3 b = clamp(ivec3(floor((idx + 0.5) / kBrick)), ivec3(0),
                                textureSize(uBrickMax, 0) - 1);
                if (texelFetch(uBrickMax, b, 0).r < uIso[layer]) {
                    vec3 lo = vec3(b) * kBrick - 0.5;
                    vec3 far = mix(lo, lo + kBrick, greaterThan(d, vec3(0.0)));
                    vec3 safe = mix(d, vec3(1e-12), lessThan(abs(d), vec3(1e-12)));
                    vec3 tAxis = (far - o) / safe;
                    float tExit = min(min(tAxis.x, tAxis.y), tAxis.z);
                    if (tExit > t) {
                        tPrev = tExit;  // still inside the brick: below the iso-value
                        t = min(tExit + 1e-3, span.y);
                        v = huAtIndex(o + t * d);
                        continue;
                    }
                }
            }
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
