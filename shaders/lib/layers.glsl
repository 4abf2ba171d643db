// Per-layer description shared by the passes (set by render/passes/Passes.cpp).
// Kinds: surfaces (iso-value of the CT or 0.5 of a segment's indicator) are ray-cast; volume layers
// accumulate a transfer function; meshes are rasterised by the mesh pass.

const int kMaxLayers = 16;
const int kKindSurface = 0;
const int kKindVolume = 1;
const int kKindMesh = 2;

uniform int uLayerCount;
uniform int uLayerKind[kMaxLayers];
uniform int uLayerIsFocus[kMaxLayers];
uniform int uLayerField[kMaxLayers];   // field slot sampled (surfaces); the CT for volumes
uniform float uLayerIso[kMaxLayers];   // in field units

// Stored positions: xyz LPS mm, w = distance t from the eye in mm, negative where there is no hit.
bool isHit(vec4 position) { return position.w >= 0.0; }
