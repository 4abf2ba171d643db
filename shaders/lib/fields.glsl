// Scalar fields in patient space: the CT (HU) in slot 0 and segments' smoothed indicators (0..1)
// in the other slots, each a R16_SNORM 3D texture on its own grid.
// Spaces: LPS mm (world); a field's index space (voxel centres at integers, from 0); its texture
// space ((index + 0.5) / dims). Value = texel * uFieldScale (HU for the CT, indicator for segments).
// Each field has a brick grid of maxima for empty-space skipping (uBricksN: mip level 0, one texel
// per kBrick^3 voxels with a one-voxel apron; level kCoarseLevel, one texel per cell of
// kCoarse^3 voxels). render/VolumeTexture.h builds them.

const int kMaxFields = 10;
const float kBrick = 4.0;
const int kCoarseLevel = 2;
const float kCoarse = kBrick * 4.0;  // kBrick * 2^kCoarseLevel

// Indexed only by dynamically uniform values (a layer's field slot), as GLSL requires.
uniform sampler3D uFields[kMaxFields];
uniform sampler3D uBricks[kMaxFields];  // texel b: the highest value in cell b, field units
uniform mat4 uFieldLpsToIndex[kMaxFields];  // affine LPS mm -> index
uniform mat3 uFieldGradToLps[kMaxFields];   // (D diag(spacing))^-T: index gradient -> LPS gradient
uniform vec3 uFieldDims[kMaxFields];
uniform float uFieldScale[kMaxFields];

float fieldAtIndex(int f, vec3 idx) {
    return texture(uFields[f], (idx + 0.5) / uFieldDims[f]).r * uFieldScale[f];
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
