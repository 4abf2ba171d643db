// Image-space curvature (umbrella operator) of SPEC.md section 2:
// kappa(p) = sum over the 4 neighbours q of |N(p) - N(q)|, with N(q) = 0 where q has no hit, so
// kappa is large along silhouettes. C++ twin: render/reference/Shading.h.

// normals: xyz unit normal, w = 1 where the layer has a hit at that texel, 0 elsewhere.
vec3 normalOrZero(sampler2D normals, ivec2 p) {
    ivec2 size = textureSize(normals, 0);
    if (p.x < 0 || p.y < 0 || p.x >= size.x || p.y >= size.y) return vec3(0.0);
    vec4 n = texelFetch(normals, p, 0);
    return n.w > 0.5 ? n.xyz : vec3(0.0);
}

float umbrellaCurvature(sampler2D normals, ivec2 p) {
    vec3 n = normalOrZero(normals, p);
    return length(n - normalOrZero(normals, p + ivec2(1, 0))) +
           length(n - normalOrZero(normals, p - ivec2(1, 0))) +
           length(n - normalOrZero(normals, p + ivec2(0, 1))) +
           length(n - normalOrZero(normals, p - ivec2(0, 1)));
}
