// Context opacity and the focus border (docs/RENDERING.md, 7.2 and 7.3).
// P: context position (LPS mm), C: focus point (LPS mm), s: focus radius (mm), w: context weight,
// I: importance (curvature, normal distance / delta, or view distance / delta; 1 where undefined).
// C++ twin: tests/reference/Shading.h.

// Distance (mm) from a context point P to the hotspot: to C itself (the paper's sphere), or to
// the view ray through C (the lens, a see-through tube; axis: unit vector from the eye to C).
float hotspotDistance(vec3 P, vec3 C, vec3 axis, bool lens) {
    vec3 d = P - C;
    return lens ? length(d - dot(d, axis) * axis) : length(d);
}

// alpha = saturate(max(dist / s, w I)), dist = hotspotDistance.
float contextAlpha(float dist, float s, float w, float I) {
    return clamp(max(dist / s, w * I), 0.0, 1.0);
}

// Where the pixel's ray eye + t dir (dir unit) meets the hotspot's back, for the inner context
// (docs/RENDERING.md, 7.9): the sphere's far side, t = a + sqrt(s^2 - (|C - eye|^2 - a^2)) with
// a = (C - eye).dir; for the lens, the plane through C facing the eye, where the ray crosses it
// within s of the axis. -1 where the ray misses it (or meets it behind the eye).
float innerContextDepth(vec3 eye, vec3 dir, vec3 C, vec3 axis, float s, bool lens) {
    vec3 e = C - eye;
    if (lens) {
        float t = dot(e, axis) / max(dot(dir, axis), 1e-6);
        return t > 0.0 && hotspotDistance(eye + t * dir, C, axis, true) <= s ? t : -1.0;
    }
    float a = dot(e, dir);
    float h = s * s - (dot(e, e) - a * a);
    float t = a + sqrt(max(h, 0.0));
    return h >= 0.0 && t > 0.0 ? t : -1.0;
}

// Luminance scale of the ring where the hotspot's edge (dist = s) crosses the context surface:
// an antialiased line widthPx pixels wide on screen, whatever the surface's slope. mmPerPx: how
// much dist changes from one pixel to the next there.
float borderScale(float dist, float mmPerPx, float s, float b, float widthPx) {
    float px = abs(dist - s) / max(mmPerPx, 1e-6);
    return 1.0 - b * clamp(0.5 * widthPx + 0.5 - px, 0.0, 1.0);
}
