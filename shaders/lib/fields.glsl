// Scalar fields in patient space: the CT (HU) in slot 0 and segments' smoothed indicators (0..1)
// in the other slots, each a R16_SNORM 3D texture on its own grid.
// Spaces: LPS mm (world); a field's index space (voxel centres at integers, from 0); its texture
// space ((index + 0.5) / dims). Value = texel * uFieldScale (HU for the CT, indicator for segments).
// Each field has a brick grid of maxima (uBricksN, one texel per kBrick^3 voxels with a one-voxel
// apron) for empty-space skipping.

const int kMaxFields = 10;
const float kBrick = 8.0;

uniform sampler3D uField0, uField1, uField2, uField3, uField4, uField5, uField6, uField7, uField8, uField9;
uniform sampler3D uBricks0, uBricks1, uBricks2, uBricks3, uBricks4, uBricks5, uBricks6, uBricks7, uBricks8,
    uBricks9;
uniform mat4 uFieldLpsToIndex[kMaxFields];  // affine LPS mm -> index
uniform mat3 uFieldGradToLps[kMaxFields];   // (D diag(spacing))^-T: index gradient -> LPS gradient
uniform vec3 uFieldDims[kMaxFields];
uniform float uFieldScale[kMaxFields];

float fieldAtIndex(int f, vec3 idx) {
    vec3 tc = (idx + 0.5) / uFieldDims[f];
    float r = 0.0;
    switch (f) {
        case 0: r = texture(uField0, tc).r; break;
        case 1: r = texture(uField1, tc).r; break;
        case 2: r = texture(uField2, tc).r; break;
        case 3: r = texture(uField3, tc).r; break;
        case 4: r = texture(uField4, tc).r; break;
        case 5: r = texture(uField5, tc).r; break;
        case 6: r = texture(uField6, tc).r; break;
        case 7: r = texture(uField7, tc).r; break;
        case 8: r = texture(uField8, tc).r; break;
        default: r = texture(uField9, tc).r; break;
    }
    return r * uFieldScale[f];
}

// The highest field value anywhere in brick b (in field units).
float brickMax(int f, ivec3 b) {
    float r = 0.0;
    switch (f) {
        case 0: r = texelFetch(uBricks0, clamp(b, ivec3(0), textureSize(uBricks0, 0) - 1), 0).r; break;
        case 1: r = texelFetch(uBricks1, clamp(b, ivec3(0), textureSize(uBricks1, 0) - 1), 0).r; break;
        case 2: r = texelFetch(uBricks2, clamp(b, ivec3(0), textureSize(uBricks2, 0) - 1), 0).r; break;
        case 3: r = texelFetch(uBricks3, clamp(b, ivec3(0), textureSize(uBricks3, 0) - 1), 0).r; break;
        case 4: r = texelFetch(uBricks4, clamp(b, ivec3(0), textureSize(uBricks4, 0) - 1), 0).r; break;
        case 5: r = texelFetch(uBricks5, clamp(b, ivec3(0), textureSize(uBricks5, 0) - 1), 0).r; break;
        case 6: r = texelFetch(uBricks6, clamp(b, ivec3(0), textureSize(uBricks6, 0) - 1), 0).r; break;
        case 7: r = texelFetch(uBricks7, clamp(b, ivec3(0), textureSize(uBricks7, 0) - 1), 0).r; break;
        case 8: r = texelFetch(uBricks8, clamp(b, ivec3(0), textureSize(uBricks8, 0) - 1), 0).r; break;
        default: r = texelFetch(uBricks9, clamp(b, ivec3(0), textureSize(uBricks9, 0) - 1), 0).r; break;
    }
    return r;
}

vec3 lpsToFieldIndex(int f, vec3 lps) { return (uFieldLpsToIndex[f] * vec4(lps, 1.0)).xyz; }
vec3 lpsDirToFieldIndex(int f, vec3 dir) { return mat3(uFieldLpsToIndex[f]) * dir; }

// Gradient (field units per mm, LPS) by central differences of one voxel in index space.
vec3 fieldGradientLps(int f, vec3 idx) {
    vec3 g;
    g.x = fieldAtIndex(f, idx + vec3(1, 0, 0)) - fieldAtIndex(f, idx - vec3(1, 0, 0));
    g.y = fieldAtIndex(f, idx + vec3(0, 1, 0)) - fieldAtIndex(f, idx - vec3(0, 1, 0));
    g.z = fieldAtIndex(f, idx + vec3(0, 0, 1)) - fieldAtIndex(f, idx - vec3(0, 0, 1));
    return uFieldGradToLps[f] * (0.5 * g);
}

// Outward surface normal (the field rises inward), flipped to face the viewer (N.V >= 0).
// V: unit vector from the surface to the eye, LPS.
vec3 surfaceNormal(int f, vec3 idx, vec3 V) {
    vec3 g = fieldGradientLps(f, idx);
    float len = length(g);
    if (len < 1e-9) return V;
    vec3 N = -g / len;
    return dot(N, V) < 0.0 ? -N : N;
}
