// Cropping (docs/RENDERING.md, 2.2): the crop box and the clip planes, LPS mm.
// What the uniforms hold: render/Clipping.h's activeClipPlanes, the hotspot's plane included, as
// render/passes/Passes.cpp's setClipUniforms sets them.

const int kMaxClipPlanes = CV_MAX_CLIP_PLANES;  // render/gl/ShaderConstants.h

// Where the CT holds no data (core/NoData.h: a stretch of the series no slice covers): every
// ray-cast layer leaves it out as a cut. CV_NO_DATA_SLABS comes with the layer plan
// (render/passes/LayerPlan.cpp); programs without it (meshes) are not cut there.
#ifndef CV_NO_DATA_SLABS
#define CV_NO_DATA_SLABS 0
#endif
#if CV_NO_DATA_SLABS > 0
uniform vec4 uNoData[CV_NO_DATA_SLABS];  // (n, from): no data where from < dot(n, P) < to
uniform float uNoDataTo[CV_NO_DATA_SLABS];

bool inNoData(vec3 P) {
    for (int k = 0; k < CV_NO_DATA_SLABS; ++k) {
        float z = dot(uNoData[k].xyz, P);
        if (z > uNoData[k].w && z < uNoDataTo[k]) return true;
    }
    return false;
}
#endif

uniform int uCropOn;
uniform vec3 uCropMin;
uniform vec3 uCropMax;
uniform int uClipPlaneCount;
uniform vec4 uClipPlanes[kMaxClipPlanes];  // (n, w): the half-space dot(n, P) + w >= 0 is kept

// Whether P (LPS mm) lies in what the crop box and the clip planes keep, and holds data.
bool insideCut(vec3 P) {
    if (uCropOn != 0 && (any(lessThan(P, uCropMin)) || any(greaterThan(P, uCropMax)))) return false;
    for (int k = 0; k < uClipPlaneCount; ++k)
        if (dot(uClipPlanes[k].xyz, P) + uClipPlanes[k].w < 0.0) return false;
#if CV_NO_DATA_SLABS > 0
    if (inNoData(P)) return false;
#endif
    return true;
}

// Narrows [t0, t1] (mm) of the ray eye + t dir (unit, LPS) to the crop box and the clip planes.
// `entry` becomes the outward normal (LPS) of the face the ray enters by where that face moves t0.
void cutSpan(vec3 eye, vec3 dir, inout float t0, inout float t1, inout vec3 entry) {
    if (uCropOn != 0) {
        vec3 safe = mix(dir, vec3(1e-12), lessThan(abs(dir), vec3(1e-12)));
        vec3 ta = (uCropMin - eye) / safe, tb = (uCropMax - eye) / safe;
        vec3 tmin = min(ta, tb), tmax = max(ta, tb);
        for (int a = 0; a < 3; ++a) {
            if (tmin[a] > t0) {
                t0 = tmin[a];
                entry = vec3(0.0);
                entry[a] = dir[a] > 0.0 ? -1.0 : 1.0;
            }
            t1 = min(t1, tmax[a]);
        }
    }
    for (int k = 0; k < uClipPlaneCount; ++k) {
        vec3 n = uClipPlanes[k].xyz;
        float side = dot(n, eye) + uClipPlanes[k].w;  // > 0: the eye is on the kept side
        float rate = dot(n, dir);
        if (abs(rate) < 1e-9) {
            if (side < 0.0) t1 = -1.0;  // parallel, and wholly cut away
        } else if (rate > 0.0) {        // entering the kept side
            float t = -side / rate;
            if (t > t0) {
                t0 = t;
                entry = -n;
            }
        } else {
            t1 = min(t1, -side / rate);
        }
    }
}
