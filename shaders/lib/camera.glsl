// The pinhole camera of render/Camera.h, in LPS mm. A pixel's ray leaves uEye along
// normalize(uForward + ndc.x * uTanHalf.x * uRight + ndc.y * uTanHalf.y * uUp), ndc in [-1,1]^2
// over the whole image (fragment shaders only: the pixel comes from gl_FragCoord).

uniform vec3 uEye;
uniform vec3 uForward;
uniform vec3 uRight;
uniform vec3 uUp;
uniform vec2 uTanHalf;
uniform vec2 uPixelOffset;  // this target's pixel (0, 0) in the whole image (GL: from bottom-left)
uniform vec2 uImageSize;    // the whole image, pixels

// Where this fragment's centre lies in the whole image, [0,1]^2 from the bottom-left: a region
// rendered by itself (Renderer::renderRegion) casts exactly the rays the whole image casts there.
vec2 imageUv() { return (gl_FragCoord.xy + uPixelOffset) / uImageSize; }

vec3 rayDirection(vec2 uv) {
    vec2 ndc = uv * 2.0 - 1.0;
    return normalize(uForward + ndc.x * uTanHalf.x * uRight + ndc.y * uTanHalf.y * uUp);
}
