// Scalar fields in patient space: the CT (HU) in slot 0 and segments' smoothed indicators (0..1)
// in the other slots, each a R16_SNORM 3D texture on its own grid.
// Spaces: LPS mm (world); a field's index space (voxel centres at integers, from 0); its texture
// space ((index + 0.5) / dims). Value = texel * uFieldScale (HU for the CT, indicator for segments).
// Each field has a brick grid of maxima for empty-space skipping (uBricks[f]: mip level 0, one
// texel per kBrick^3 voxels with a one-voxel apron; level kCoarseLevel, one texel per cell of
// kCoarse^3 voxels). render/VolumeTexture.h builds them. The CV_ constants come from C++
// (render/gl/ShaderConstants.h), compiled into every shader.

const int kMaxFields = CV_MAX_FIELDS;
const float kBrick = float(CV_BRICK);
const int kCoarseLevel = CV_COARSE_LEVEL;
const float kCoarse = kBrick * float(1 << kCoarseLevel);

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

// A value's grey at a window and level (cut faces, the inner context):
// saturate((v - (level - W/2)) / W), W = max(window, 1). C++ twin: tests/reference/Shading.h.
float windowGrey(float v, float window, float level) {
    float w = max(window, 1.0);
    return clamp((v - (level - 0.5 * w)) / w, 0.0, 1.0);
}

// The CT prefiltered for thick slices (render/VolumeTexture.h, smoothingPrefilter: a Gaussian of
// 0.6 voxels on each axis), on the CT's grid, same scale; bound by the normals pass only
// (docs/RENDERING.md, 4.2).
uniform sampler3D uSmoothCt;

// The cubic B-spline approximation of 3D texture tex on field f's grid at index idx (C2 across
// voxels, where trilinear interpolation has kinks at every slice): 64 voxels weighted, read as 8
// trilinear fetches placed by the weights (Sigg and Hadwiger, GPU Gems 2, chapter 20).
float bsplineOf(sampler3D tex, int f, vec3 idx) {
    vec3 i0 = floor(idx), a = idx - i0;
    vec3 w0 = (1.0 - a) * (1.0 - a) * (1.0 - a) / 6.0;
    vec3 w1 = (4.0 - 6.0 * a * a + 3.0 * a * a * a) / 6.0;
    vec3 w3 = a * a * a / 6.0;
    vec3 w2 = 1.0 - w0 - w1 - w3;
    vec3 g0 = w0 + w1, g1 = w2 + w3;
    vec3 h0 = i0 - 1.0 + w1 / g0, h1 = i0 + 1.0 + w3 / g1;
    float r = 0.0;
    for (int n = 0; n < 8; ++n) {
        bvec3 upper = bvec3((n & 1) != 0, (n & 2) != 0, (n & 4) != 0);
        vec3 g = mix(g0, g1, upper);
        r += g.x * g.y * g.z * texture(tex, (mix(h0, h1, upper) + 0.5) / uFieldDims[f]).r;
    }
    return r * uFieldScale[f];
}

// The CT's smooth reconstruction on thick slices: the cubic B-spline of its prefiltered copy.
// C++ twin: the reference's Field::smoothAtIndex.
float smoothCtAtIndex(vec3 idx) { return bsplineOf(uSmoothCt, 0, idx); }

// The field at idx, or (smoothed, the CT only) its smooth reconstruction.
float fieldSample(int f, vec3 idx, bool smoothed) {
    return smoothed ? smoothCtAtIndex(idx) : fieldAtIndex(f, idx);
}

// Gradient (field units per mm, LPS) by central differences of one voxel in index space, one axis
// at a time (a stencil across the axes at once, a tetrahedron, samples off thin shells such as a
// skull's skin and turns their normals), of the field or of the CT's smooth reconstruction.
vec3 fieldGradientLps(int f, vec3 idx, bool smoothed) {
    vec3 g;
    g.x = fieldSample(f, idx + vec3(1, 0, 0), smoothed) - fieldSample(f, idx - vec3(1, 0, 0), smoothed);
    g.y = fieldSample(f, idx + vec3(0, 1, 0), smoothed) - fieldSample(f, idx - vec3(0, 1, 0), smoothed);
    g.z = fieldSample(f, idx + vec3(0, 0, 1), smoothed) - fieldSample(f, idx - vec3(0, 0, 1), smoothed);
    return uFieldGradToLps[f] * (0.5 * g);
}

// Outward surface normal (the field rises inward), flipped to face the viewer (N.V >= 0).
// V: unit vector from the surface to the eye, LPS. `smoothed`: from the CT's smooth reconstruction.
vec3 surfaceNormal(int f, vec3 idx, vec3 V, bool smoothed) {
    vec3 g = fieldGradientLps(f, idx, smoothed);
    float len = length(g);
    if (len < 1e-9) return V;
    vec3 N = -g / len;
    return dot(N, V) < 0.0 ? -N : N;
}
