// Context opacity and the focus border of SPEC.md section 2.
// P: context position (LPS mm), C: focus point (LPS mm), s: focus radius (mm), w: context weight,
// I: importance (curvature, normal distance / delta, or view distance / delta; 1 where undefined).
// C++ twin: render/reference/Shading.h.

float contextAlpha(vec3 P, vec3 C, float s, float w, float I) {
    float d = length(C - P) / s;
    return clamp(max(d, w * I), 0.0, 1.0);
}

// Luminance scale for the ring where the sphere cuts the context surface.
float borderScale(vec3 P, vec3 C, float s, float b) {
    float r = length(P - C);
    return (r >= 0.95 * s && r <= s) ? 1.0 - b : 1.0;
}
