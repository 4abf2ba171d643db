// Deferred shading functions (docs/RENDERING.md, 6). Pure functions of unit vectors in LPS:
// N outward normal, V surface->eye, L surface->light. LUTs are 256-entry RGB tables over [0,1].
// C++ twin: tests/reference/Shading.h (tests compare the two).

const int kShaderSkin = CV_SHADER_SKIN;  // render::SurfaceShader
const int kShaderBone = CV_SHADER_BONE;
const int kShaderDiffuse = CV_SHADER_DIFFUSE;
const int kShaderGooch = CV_SHADER_GOOCH;

float saturate(float x) { return clamp(x, 0.0, 1.0); }

// Linear interpolation between the 256 table entries, as the CPU twin does.
vec3 lutLookup(sampler2D lut, float x) {
    return texture(lut, vec2((saturate(x) * 255.0 + 0.5) / 256.0, 0.5)).rgb;
}

vec3 shadeBone(sampler2D lutBone, vec3 N, vec3 V, vec3 L) {
    float A = 0.5 * dot(N, L) + 0.5;
    float B = 0.7 - 0.3 * dot(L, V);
    float Cb = B * (0.5 - 0.5 * dot(N, V));
    return lutLookup(lutBone, saturate(0.6 * A + 0.5 * Cb));
}

// Blood under the skin reddens its shadows: where A <= 0.5 green and blue fade with depth of shadow.
vec3 skinShadowShift(vec3 c, float A) {
    float s = saturate((0.5 - A) * 2.0);
    return vec3(c.r, c.g * (1.0 - 0.35 * s), c.b * (1.0 - 0.45 * s));
}

vec3 shadeSkin(sampler2D lutSkin, vec3 N, vec3 V, vec3 L) {
    float NV = dot(N, V);
    float A = 0.5 * dot(N, L) + 0.45;
    float B = 0.6 - 0.4 * dot(L, V);
    vec3 R = 2.0 * NV * N - V;
    float Bp = pow(saturate(dot(R, L)), 4.0);
    float Cs = 0.5 * B * Bp + 0.5;
    float D = 0.9 * pow(saturate(1.0 - NV), 3.0);
    vec3 cDiff = skinShadowShift(lutLookup(lutSkin, A), A);
    vec3 cSide = (1.0 - NV) * lutLookup(lutSkin, Cs);
    vec3 cHi = lutLookup(lutSkin, D);
    return 0.8 * cDiff + 0.25 * cSide + 0.15 * cHi + vec3(0.1 * Bp);
}

vec3 shadeDiffuse(vec3 albedo, float ambient, vec3 N, vec3 L) {
    return albedo * (ambient + (1.0 - ambient) * max(dot(N, L), 0.0));
}

// Gooch cool-to-warm: k = 0.5 (1 + N.L) runs from a cool blue to a warm yellow, each mixed with
// the albedo.
vec3 shadeGooch(vec3 albedo, vec3 N, vec3 L) {
    float k = 0.5 * (1.0 + dot(N, L));
    vec3 cool = vec3(0.0, 0.0, 0.55) + 0.25 * albedo;
    vec3 warm = vec3(0.3, 0.3, 0.0) + 0.6 * albedo;
    return mix(cool, warm, k);
}

vec3 shadeSurface(int kind, sampler2D lutSkin, sampler2D lutBone, vec3 albedo, float ambient,
                  vec3 N, vec3 V, vec3 L) {
    if (kind == kShaderSkin) return shadeSkin(lutSkin, N, V, L);
    if (kind == kShaderBone) return shadeBone(lutBone, N, V, L);
    if (kind == kShaderDiffuse) return shadeDiffuse(albedo, ambient, N, L);
    return shadeGooch(albedo, N, L);
}
