// The part of a pixel's ray that the layers may use: inside the CT's hull of voxel centres, the
// crop box and the clip planes. A surface hit exactly where that part begins is a cut face.
// Needs lib/fields.glsl and lib/clip.glsl before it.

struct RaySpan {
    float t0, t1;  // mm along the ray; empty where t0 > t1
    vec3 entry;    // outward normal (LPS, unit) of the face the ray enters by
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
    return s;
}

// Whether a hit at t (mm) of the ray lies on a cut face: where the span begins, the eye outside.
bool onCutFace(RaySpan s, float t) { return s.t0 > 0.0 && abs(t - s.t0) < 1e-3; }
