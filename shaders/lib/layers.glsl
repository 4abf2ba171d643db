// Per-layer description shared by the passes. Kinds: surfaces (iso-value of the CT or 0.5 of a
// segment's indicator) are ray-cast; volume layers accumulate a transfer function; meshes are
// rasterised by the mesh pass.
// The layer plan is compiled in (render/passes/LayerPlan.cpp: shaderDefines): the count, kinds,
// roles and field slots are constants, and per-layer code is a function of its layer index
// called once per layer through CV_EACH_LAYER(F), which expands to F(0); F(1); ... With the index
// a constant, the compiler keeps only the code of the kinds present. That matters: llvmpipe (and
// a GPU on a divergent branch) runs both sides of every branch with lanes masked, so code for an
// absent kind would cost every pixel (measured: a fifth of a camera frame).

const int kMaxLayers = CV_MAX_LAYERS;  // render/gl/ShaderConstants.h
const int kKindSurface = CV_KIND_SURFACE;  // render/passes/LayerKind.h
const int kKindVolume = CV_KIND_VOLUME;
const int kKindMesh = CV_KIND_MESH;

const int kLayerCount = CV_LAYER_COUNT;
const int kLayerKind[kMaxLayers] = int[kMaxLayers](CV_LAYER_KINDS);
const int kLayerIsFocus[kMaxLayers] = int[kMaxLayers](CV_LAYER_FOCUS);
const int kLayerField[kMaxLayers] = int[kMaxLayers](CV_LAYER_FIELDS);  // field slot (the CT for volumes)
const int kFocusSurface = CV_FOCUS_SURFACE;  // the first focus surface layer (proximity's target)
const bool kHasFocusSurface = CV_HAS_FOCUS_SURFACE != 0;

uniform float uLayerIso[kMaxLayers];  // in field units

// Stored positions: xyz LPS mm, w = distance t from the eye in mm, negative where there is no hit.
bool isHit(vec4 position) { return position.w >= 0.0; }
