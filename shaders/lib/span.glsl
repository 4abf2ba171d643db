// The part of a pixel's ray that the layers may use: inside the CT's hull of voxel centres, the
// crop box and the clip planes. A surface hit exactly where that part begins is a cut face.
// Needs lib/fields.glsl and lib/clip.glsl before it.

struct RaySpan {
    float t0, t1;  // mm along the ray; empty where t0 > t1
    vec3 entry;    // outward normal (LPS, unit) of the face the ray enters by
#if CV_NO_DATA_SLABS > 0
    // Where the ray crosses each slab of no data (lib/clip.glsl): (enter, leave) in mm, enter >
    // leave where it does not. The far side of each is a cut face.
    vec2 noData[CV_NO_DATA_SLABS];
#endif
};

RaySpan raySpan(vec3 eye, vec3 dir) {
    vec3 o = lpsToFieldIndex(0, eye);
    vec3 d = lpsDirToFieldIndex(0, dir);
    vec3 safe = mix(d, vec3(1e-12), lessThan(abs(d), vec3(1e-12)));
    vec3 ta = (vec3(0.0) - o) / safe;
    vec3 tb = (uFieldDims[0] - 1.0 - o) / safe;
    vec3 tmin = min(ta, tb), tmax = max(ta, tb);
    RaySpan s;
    s.t0 = 0.0;
    s.t1 = min(min(tmax.x, tmax.y), tmax.z);
    s.entry = -dir;
    for (int a = 0; a < 3; ++a)
        if (tmin[a] > s.t0) {
            s.t0 = tmin[a];
            vec3 n = vec3(0.0);
            n[a] = d[a] > 0.0 ? -1.0 : 1.0;                 // in index space
            s.entry = normalize(uFieldGradToLps[0] * n);  // a plane's normal maps as a gradient
        }
    cutSpan(eye, dir, s.t0, s.t1, s.entry);
#if CV_NO_DATA_SLABS > 0
    for (int k = 0; k < CV_NO_DATA_SLABS; ++k) {
        vec3 n = uNoData[k].xyz;
        float z0 = dot(n, eye), rate = dot(n, dir);
        if (abs(rate) < 1e-9) {
            bool within = z0 > uNoData[k].w && z0 < uNoDataTo[k];
            s.noData[k] = within ? vec2(-1e30, 1e30) : vec2(1.0, -1.0);
        } else {
            float ta = (uNoData[k].w - z0) / rate, tb = (uNoDataTo[k] - z0) / rate;
            s.noData[k] = vec2(min(ta, tb), max(ta, tb));
        }
    }
#endif
    return s;
}

// Whether a hit at t (mm) of the ray lies on a cut face: where the span begins, the eye outside,
// or where the ray leaves a slab of no data.
bool onCutFace(RaySpan s, float t) {
#if CV_NO_DATA_SLABS > 0
    for (int k = 0; k < CV_NO_DATA_SLABS; ++k)
        if (s.noData[k].x < s.noData[k].y && abs(t - s.noData[k].y) < 1e-3) return true;
#endif
    return s.t0 > 0.0 && abs(t - s.t0) < 1e-3;
}

// The outward normal (LPS, unit) of the cut face a hit at t lies on (onCutFace).
vec3 cutFaceNormal(RaySpan s, float t) {
#if CV_NO_DATA_SLABS > 0
    for (int k = 0; k < CV_NO_DATA_SLABS; ++k)
        if (s.noData[k].x < s.noData[k].y && abs(t - s.noData[k].y) < 1e-3) return uNoData[k].xyz;
#endif
    return s.entry;
}
