// Sampling the CT volume in patient space.
// Spaces: LPS mm (world); index space (voxel centres at integers, i,j,k from 0); texture space
// ((index + 0.5) / dims). The volume texture is R16_SNORM holding HU / 32767.

uniform sampler3D uVolume;
uniform vec3 uDims;             // voxels along i, j, k
uniform mat4 uLpsToIndex;       // affine LPS mm -> index
uniform mat3 uIndexGradToLps;   // (D diag(spacing))^-T: index-space gradient -> LPS gradient

const float kHuScale = 32767.0;

// HU at a continuous index (trilinear, clamped to the edge voxels).
float huAtIndex(vec3 idx) {
    return texture(uVolume, (idx + 0.5) / uDims).r * kHuScale;
}

// Gradient of HU in LPS (HU per mm) by central differences of one voxel in index space.
vec3 gradientLps(vec3 idx) {
    vec3 g;
    g.x = huAtIndex(idx + vec3(1, 0, 0)) - huAtIndex(idx - vec3(1, 0, 0));
    g.y = huAtIndex(idx + vec3(0, 1, 0)) - huAtIndex(idx - vec3(0, 1, 0));
    g.z = huAtIndex(idx + vec3(0, 0, 1)) - huAtIndex(idx - vec3(0, 0, 1));
    return uIndexGradToLps * (0.5 * g);
}

// Outward surface normal (density rises inward), flipped to face the viewer (N.V >= 0).
// V: unit vector from the surface to the eye, LPS.
vec3 surfaceNormal(vec3 idx, vec3 V) {
    vec3 g = gradientLps(idx);
    float len = length(g);
    if (len < 1e-6) return V;
    vec3 N = -g / len;
    return dot(N, V) < 0.0 ? -N : N;
}
