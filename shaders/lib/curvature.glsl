// Image-space curvature (umbrella operator; docs/RENDERING.md, 4.3):
// kappa(p) = sum over the 4 neighbours q of |N(p) - N(q)|, with N(q) = 0 where q has no hit, so
// kappa is large along silhouettes. For a volume layer the same operator over its accumulated
// colour is the image-space high-pass that serves as its importance.
// Independent of resolution: the neighbours lie a fixed distance on screen, `scalePx` pixels
// (the pixels that span one pixel of the reference 600-pixel-high frame: 2 at 1200 rows, 0.5 at
// 300). Where that is a pixel or more, they are round(scalePx) pixels away; below a pixel they
// are the next pixels and kappa is scaled by scalePx (a smooth surface's |N(p) - N(q)| grows
// with the distance; a silhouette one pixel wide then weighs as one of the reference frame's).
// Neighbours outside the image count as p itself: the image's edge is no silhouette.
// C++ twin: tests/reference/Shading.h.

// Layer `layer` of `normals`: xyz the unit normal (or premultiplied colour), w > 0 where it has a hit.
vec3 normalOrZero(sampler2DArray normals, ivec2 p, int layer) {
    vec4 n = texelFetch(normals, ivec3(p, layer), 0);
    return n.w > 0.0 ? n.xyz : vec3(0.0);
}

float umbrellaCurvature(sampler2DArray normals, ivec2 p, int layer, float scalePx) {
    ivec2 size = textureSize(normals, 0).xy;
    int o = max(1, int(floor(scalePx + 0.5)));
    vec3 n = normalOrZero(normals, p, layer);
    ivec2 q[4] = ivec2[4](p + ivec2(o, 0), p - ivec2(o, 0), p + ivec2(0, o), p - ivec2(0, o));
    float k = 0.0;
    for (int j = 0; j < 4; ++j) {
        bool inside = all(greaterThanEqual(q[j], ivec2(0))) && all(lessThan(q[j], size));
        k += inside ? length(n - normalOrZero(normals, q[j], layer)) : 0.0;
    }
    return k * min(scalePx, 1.0);
}
