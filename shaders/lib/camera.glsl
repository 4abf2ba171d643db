// The pinhole camera of render/Camera.h, in LPS mm. A pixel's ray leaves uEye along
// normalize(uForward + ndc.x * uTanHalf.x * uRight + ndc.y * uTanHalf.y * uUp), ndc in [-1,1]^2.

uniform vec3 uEye;
uniform vec3 uForward;
uniform vec3 uRight;
uniform vec3 uUp;
uniform vec2 uTanHalf;

vec3 rayDirection(vec2 uv) {
    vec2 ndc = uv * 2.0 - 1.0;
    return normalize(uForward + ndc.x * uTanHalf.x * uRight + ndc.y * uTanHalf.y * uUp);
}
