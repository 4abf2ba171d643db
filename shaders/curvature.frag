// Stage 1, curvature: image-space umbrella curvature of every layer's stored normals (or, for
// volume layers, of their colour).
// In:  uNormals, one array layer per layer (xyz LPS unit normal or colour, w > 0 on a hit).
// Out: uCurvatureOut layer i = kappa of layer i at this texel (0 where it has no hit).
#version 450 core

#include "lib/curvature.glsl"
#include "lib/layers.glsl"

uniform sampler2DArray uNormals;
uniform float uScalePx;  // pixels of this image per pixel of the 600-row reference frame
layout(r32f, binding = CV_IMAGE_CURVATURE) uniform writeonly image2DArray uCurvatureOut;

ivec2 gPixel;

void curvatureOf(int i) {
    float k = texelFetch(uNormals, ivec3(gPixel, i), 0).w > 0.0 ? umbrellaCurvature(uNormals, gPixel, i, uScalePx) : 0.0;
    imageStore(uCurvatureOut, ivec3(gPixel, i), vec4(k));
}

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    CV_EACH_LAYER(curvatureOf)
}
