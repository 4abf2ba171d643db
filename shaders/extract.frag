// Stage 1, layer extraction: one ray per pixel finds every ray-cast layer (paper section 4).
// In:  the fields (lib/fields.glsl), the camera (lib/camera.glsl), the layers (lib/layers.glsl),
//      the sampling step in voxels, the volume layers' transfer functions (one row each).
// Out: uPositionsOut layer i: (LPS mm of layer i's hit, t mm from the eye), w = -1 on a miss;
//      for volume layers also uColorsOut layer i: the accumulated premultiplied RGBA. Written as
//      image stores, so any number of layers fits one pass.
// Context layers are chained front to back: each starts at the latest context hit before it
// (docs/RENDERING.md, 3.3). Every focus layer starts at the last context hit; a volume focus
// integrates from there to the nearest focus surface. A surface is the first
// sample at or above its iso-value, refined by bisection; cells whose maximum lies below the
// iso-value are jumped over. A volume layer integrates from its start up to the next surface hit.
// Rays run only where the crop box and the clip planes keep the CT, and not through slabs of no
// data (lib/span.glsl): a surface met where that begins, or beyond no data, is a cut face (the
// normals pass marks it).
#version 450 core

#include "lib/fields.glsl"
#include "lib/clip.glsl"
#include "lib/span.glsl"
#include "lib/layers.glsl"
#include "lib/camera.glsl"

uniform float uStepVoxels;
uniform int uSkipEmpty;
layout(rgba32f, binding = CV_IMAGE_POSITIONS) uniform writeonly image2DArray uPositionsOut;
layout(rgba16f, binding = CV_IMAGE_NORMALS) uniform writeonly image2DArray uColorsOut;
uniform sampler2D uTransfer;     // rows: volume layers; columns: HU over uTransferRange
uniform vec2 uTransferRange;     // HU at the first and last column
uniform int uTransferRow[kMaxLayers];
uniform float uTransferRows;

vec3 gEye;
vec3 gDir;
RaySpan gRay;  // this pixel's ray: its span and its crossings of no data (lib/span.glsl)

#if CV_PROXY
// Per surface layer i, the depths of the nearest face by which this pixel's ray enters the coarse
// cells where its field may reach its iso-value (array layer 2i) and of the farthest by which it
// leaves them (2i + 1), drawn with near and far planes uProxyNearFar (render/passes/Passes.h,
// ProxyPass).
uniform sampler2DArray uProxy;
uniform vec2 uProxyNearFar;

// mm along this pixel's ray of a depth of the proxies' projection.
float proxyT(float depth) {
    float n = uProxyNearFar.x, f = uProxyNearFar.y;
    float zView = (-2.0 * f * n / (f - n)) / ((2.0 * depth - 1.0) - (f + n) / (f - n));
    return zView / dot(gDir, uForward);
}

// How far a proxy's distance may lie from the face's true crossing: the depth buffer's precision
// (it falls with the square of the depth over the near plane's) and the rounding of the rest.
float proxyMargin(float t) { return 0.02 + 1e-5 * t + 3e-7 * t * t / uProxyNearFar.x; }
#endif

#if CV_NO_DATA_SLABS > 0
// A step of the march from prev (everything up to it below the iso-value) to next, kept out of the
// slabs of no data: a step that reaches one samples its near side first, and then goes on from its
// far side, where the first sample at or above the iso-value is a hit on a cut face.
void avoidNoData(inout float prev, inout float next) {
    for (int k = 0; k < CV_NO_DATA_SLABS; ++k) {
        vec2 slab = gRay.noData[k];
        if (slab.x < slab.y && slab.y > prev && slab.x < next) {
            if (prev < slab.x) {
                next = min(next, slab.x);
            } else {
                prev = slab.y;
                next = slab.y;
            }
        }
    }
}
#endif

// First t in [ta, tb] where field f reaches iso; -1 if none. With CV_PROXY, `proxy` is the layer's
// occupancy proxy, and the march does only the part of its work that can find the surface: the
// same samples from the first one that can (the comment below says why).
// Shaped for SIMD lanes (a GPU's, or llvmpipe's, which runs both sides of every branch with lanes
// masked): each step takes exactly one sample, after a jump over an empty cell (a coarse one when
// it is empty, else a brick) or a step of dt alike, so no lane's sample is wasted; the march only
// brackets the crossing and the bisection runs once, after the loop (inside it, its six samples
// cost every lane six samples a step: measured 3x slower).
float marchSurface(int f, float iso, float ta, float tb, vec2 proxy) {
    vec3 o = lpsToFieldIndex(f, gEye);
    vec3 d = lpsDirToFieldIndex(f, gDir);
    float dt = uStepVoxels / max(max(abs(d.x), abs(d.y)), abs(d.z));
    vec3 invD = 1.0 / mix(d, vec3(1e-12), lessThan(abs(d), vec3(1e-12)));
    // Cells of side s partition index space into [s b - 0.5, s b + s - 0.5); the ray in cell units
    // of bricks and of coarse cells, and in texture coordinates.
    vec3 forward = mix(vec3(0.0), vec3(1.0), greaterThan(d, vec3(0.0)));  // the side a ray leaves by
    vec3 oBrick = (o + 0.5) / kBrick, dBrick = d / kBrick;
    vec3 oCoarse = (o + 0.5) / kCoarse, dCoarse = d / kCoarse;
    vec3 oTex = (o + 0.5) / uFieldDims[f], dTex = d / uFieldDims[f];
    ivec3 lastBrick = textureSize(uBricks[f], 0) - 1;
    ivec3 lastCoarse = textureSize(uBricks[f], kCoarseLevel) - 1;

    float tPrev = ta;  // last point known to lie below iso
    float t = ta;
#if CV_NO_DATA_SLABS > 0
    avoidNoData(tPrev, t);
#endif
#if CV_PROXY
    // No occupied cell on the ray: no sample reaches iso. Beyond the farthest exit none can: the
    // march may end there (its samples before are the same; docs/RENDERING.md, 3.2).
    if (proxy.x >= CV_PROXY_NONE) return -1.0;
    tb = min(tb, -proxy.y + proxyMargin(-proxy.y));
    // The coarse cell just before the nearest entry. Where it is empty and the ray crosses it for
    // longer than a step past where the march could first sample it, every sample the march
    // takes in it jumps to its exit: the march's state after it is known without taking them.
    // Before the cell the ray meets no occupied one, so no sample there reaches iso.
    float tq = proxy.x - proxyMargin(proxy.x);
    if (uSkipEmpty != 0 && tq > ta) {
        ivec3 coarse = ivec3(floor(oCoarse + tq * dCoarse));
        if (texelFetch(uBricks[f], clamp(coarse, ivec3(0), lastCoarse), kCoarseLevel).r < iso) {
            vec3 cell = vec3(coarse);
            vec3 tOut = ((cell + forward) * kCoarse - 0.5 - o) * invD;
            vec3 tIn = ((cell + (1.0 - forward)) * kCoarse - 0.5 - o) * invD;
            float tExit = min(min(tOut.x, tOut.y), tOut.z);
            float tEnter = max(max(tIn.x, tIn.y), tIn.z);
            bool known = tEnter < tq && max(ta, tEnter) + dt + 3e-3 < tExit;
#if CV_NO_DATA_SLABS > 0
            for (int k = 0; k < CV_NO_DATA_SLABS; ++k) {  // no slab the march would step around
                vec2 slab = gRay.noData[k];
                known = known && (slab.x >= slab.y || slab.y <= ta || slab.x >= tExit + 2e-3);
            }
#endif
            if (known) {
                if (tExit >= tb) return -1.0;  // empty up to the end
                tPrev = tExit;
                t = min(tExit + 1e-3, tb);
            }
        }
    }
#endif
    float v = texture(uFields[f], oTex + t * dTex).r * uFieldScale[f];
    bool found = false;
    for (int guard = 0; guard < 100000; ++guard) {
        if (v >= iso) {
            found = true;
            break;
        }
        if (t >= tb) break;
        float prev = t, next = min(t + dt, tb);
        if (uSkipEmpty != 0) {
            ivec3 coarse = ivec3(floor(oCoarse + t * dCoarse));
            ivec3 brick = ivec3(floor(oBrick + t * dBrick));
            bool coarseEmpty = texelFetch(uBricks[f], clamp(coarse, ivec3(0), lastCoarse), kCoarseLevel).r < iso;
            if (coarseEmpty || texelFetch(uBricks[f], clamp(brick, ivec3(0), lastBrick), 0).r < iso) {
                float side = coarseEmpty ? kCoarse : kBrick;
                vec3 cell = coarseEmpty ? vec3(coarse) : vec3(brick);
                vec3 tAxis = ((cell + forward) * side - 0.5 - o) * invD;
                float tExit = min(min(tAxis.x, tAxis.y), tAxis.z);
                if (tExit >= tb) break;  // empty up to the end
                if (tExit > t) {
                    prev = tExit;  // still inside the cell: below iso
                    next = min(tExit + 1e-3, tb);
                }
            }
        }
#if CV_NO_DATA_SLABS > 0
        avoidNoData(prev, next);
        if (prev >= tb) break;
#endif
        tPrev = prev;
        t = next;
        v = texture(uFields[f], oTex + t * dTex).r * uFieldScale[f];
    }
    if (!found) return -1.0;
    float a = tPrev, b = t;
    for (int n = 0; n < 6; ++n) {
        float m = 0.5 * (a + b);
        if (texture(uFields[f], oTex + m * dTex).r * uFieldScale[f] >= iso) b = m; else a = m;
    }
    return b;
}

// Front-to-back integration of the CT through layer i's transfer function over [ta, tb].
// Opacity in the table is per millimetre. Returns premultiplied RGBA; tFirst receives where the
// accumulated opacity first exceeds 2 % (the layer's position), -1 if never.
vec4 integrateVolume(int i, float ta, float tb, out float tFirst) {
    vec3 o = lpsToFieldIndex(0, gEye);
    vec3 d = lpsDirToFieldIndex(0, gDir);
    float dt = uStepVoxels / max(max(abs(d.x), abs(d.y)), abs(d.z));
    float row = (float(uTransferRow[i]) + 0.5) / uTransferRows;
    vec4 acc = vec4(0.0);
    tFirst = -1.0;
    for (float t = ta; t < tb && acc.a < 0.99; t += dt) {
#if CV_NO_DATA_SLABS > 0
        if (inNoData(gEye + t * gDir)) continue;  // nothing known there: no matter
#endif
        float hu = fieldAtIndex(0, o + t * d);
        float x = (hu - uTransferRange.x) / (uTransferRange.y - uTransferRange.x);
        vec4 c = texture(uTransfer, vec2(clamp(x, 0.0, 1.0), row));
        float a = 1.0 - pow(1.0 - clamp(c.a, 0.0, 0.999), min(dt, tb - t));
        acc += (1.0 - acc.a) * vec4(c.rgb * a, a);
        if (tFirst < 0.0 && acc.a > 0.02) tFirst = t;
    }
    return acc;
}

void storeVolume(ivec2 p, int i, float ta, float tb) {
    float tFirst;
    vec4 c = integrateVolume(i, ta, tb, tFirst);
    if (tFirst < 0.0) return;
    imageStore(uPositionsOut, ivec3(p, i), vec4(gEye + tFirst * gDir, tFirst));
    imageStore(uColorsOut, ivec3(p, i), c);
}

// State of this pixel's ray while the layers are visited in order (CV_EACH_LAYER).
ivec2 gPixel;
vec2 gSpan;               // the ray's entry and exit: the CT's hull, the crop and the clip planes
float gStart;             // the latest context hit (or the entry point)
int gPendingVolume = -1;  // a volume layer waiting for the next surface
float gVolumeStart;
float gNearestFocus;

vec2 layerProxy(int i) {
#if CV_PROXY
    float entry = texelFetch(uProxy, ivec3(gPixel, 2 * i), 0).r;
    float exit = texelFetch(uProxy, ivec3(gPixel, 2 * i + 1), 0).r;
    return vec2(entry < 1.0 ? proxyT(entry) : CV_PROXY_NONE, exit > 0.0 ? -proxyT(exit) : CV_PROXY_NONE);
#else
    return vec2(0.0);
#endif
}

void clearLayer(int i) {
    if (kLayerKind[i] == kKindMesh) return;
    imageStore(uPositionsOut, ivec3(gPixel, i), vec4(0.0, 0.0, 0.0, -1.0));
    if (kLayerKind[i] == kKindVolume) imageStore(uColorsOut, ivec3(gPixel, i), vec4(0.0));
}

// Contexts, chained in order.
void contextLayer(int i) {
    if (kLayerIsFocus[i] != 0 || kLayerKind[i] == kKindMesh) return;
    if (kLayerKind[i] == kKindVolume) {
        gPendingVolume = i;
        gVolumeStart = gStart;
        return;
    }
    float t = marchSurface(kLayerField[i], uLayerIso[i], gStart, gSpan.y, layerProxy(i));
    if (t < 0.0) return;
    imageStore(uPositionsOut, ivec3(gPixel, i), vec4(gEye + t * gDir, t));
    if (gPendingVolume >= 0) {
        storeVolume(gPixel, gPendingVolume, gVolumeStart, t);
        gPendingVolume = -1;
    }
    gStart = t;
}

// Focus layers, each from the last context hit.
void focusLayer(int i) {
    if (kLayerIsFocus[i] == 0 || kLayerKind[i] != kKindSurface) return;
    float t = marchSurface(kLayerField[i], uLayerIso[i], gStart, gSpan.y, layerProxy(i));
    if (t < 0.0) return;
    imageStore(uPositionsOut, ivec3(gPixel, i), vec4(gEye + t * gDir, t));
    gNearestFocus = min(gNearestFocus, t);
}

// A volume focus: all matter from the last context hit to the nearest focus surface (the paper's
// stag beetle: the inside rendered directly, under a context surface).
void volumeFocus(int i) {
    if (kLayerIsFocus[i] == 0 || kLayerKind[i] != kKindVolume) return;
    storeVolume(gPixel, i, gStart, gNearestFocus);
}

void main() {
    gEye = uEye;
    gDir = rayDirection(imageUv());
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(clearLayer)
    gRay = raySpan(gEye, gDir);
    gSpan = vec2(gRay.t0, gRay.t1);
    if (gSpan.x > gSpan.y) return;
    gStart = gSpan.x;
    gNearestFocus = gSpan.y;
    CV_EACH_LAYER(contextLayer)
    CV_EACH_LAYER(focusLayer)
    CV_EACH_LAYER(volumeFocus)
    if (gPendingVolume >= 0) storeVolume(gPixel, gPendingVolume, gVolumeStart, gNearestFocus);
}
