// Image-space curvature (umbrella operator) of SPEC.md section 2:
// kappa(p) = sum over the 4 neighbours q of |N(p) - N(q)|, with N(q) = 0 where q has no hit, so
// kappa is large along silhouettes. For a volume layer the same operator over its accumulated
// colour is the image-space high-pass that serves as its importance.
// C++ twin: render/reference/Shading.h.

// Layer `layer` of `normals`: xyz the unit normal (or premultiplied colour), w > 0 where it has a hit.
vec3 normalOrZero(sampler2DArray normals, ivec2 p, int layer) {
    ivec2 size = textureSize(normals, 0).xy;
    if (p.x < 0 || p.y < 0 || p.x >= size.x || p.y >= size.y) return vec3(0.0);
    vec4 n = texelFetch(normals, ivec3(p, layer), 0);
    return n.w > 0.0 ? n.xyz : vec3(0.0);
}

float umbrellaCurvature(sampler2DArray normals, ivec2 p, int layer) {
    vec3 n = normalOrZero(normals, p, layer);
    return length(n - normalOrZero(normals, p + ivec2(1, 0), layer)) +
           length(n - normalOrZero(normals, p - ivec2(1, 0), layer)) +
           length(n - normalOrZero(normals, p + ivec2(0, 1), layer)) +
           length(n - normalOrZero(normals, p - ivec2(0, 1), layer));
}
