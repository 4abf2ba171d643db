// Stage 2, compositing (every frame; its cost depends on pixels and layers only, never the volume):
// one texel per layer, blended with the hotspot.
// In:  uShaded layer i (shade.frag: t, colour, importance I); the camera (a hit's position is
//      eye + t ray); the focus point uFocusPoint (LPS mm), radius uRadius (mm), context weight,
//      border strength and ring width (pixels), the hotspot's shape (sphere or lens), background.
// Out: oColor, premultiplied RGBA: background, then the focus surface hits from farthest to
//      nearest, each over what lies behind it by its layer's opacity uOpacity (1: the nearest
//      hides the rest, as the paper draws the focus), a
//      volume focus over it (premultiplied, it ends at that surface), then every
//      context hit in front of it from farthest to nearest with alpha = saturate(max(dist/s, w I))
//      (dist: to C, or to the view ray through C for the lens); a volume layer's own alpha is
//      scaled by the same factor. Layers occlude by depth whatever their kind: a context hit
//      behind the nearest focus hit is hidden by it.
// With CV_INNER_CONTEXT, inside the hotspot where no focus (surface or volume) lies under the
// pixel, the CT's grey values on the hotspot's back (innerContextDepth) go at uInnerOpacity
// behind the context hits in front of it, so that a cleared context is no dark hole
// (docs/RENDERING.md, 7.9).
// Context hits lie front to back in layer order (extraction chains them), so they blend in
// reverse layer order; mesh layers are rasterised apart from that chain, and a plan with any
// sorts its hits by t.
#version 450 core

#include "lib/importance.glsl"
#include "lib/fields.glsl"
#include "lib/layers.glsl"
#include "lib/camera.glsl"

uniform usampler2DArray uShaded;
uniform int uHasFocusPoint;
uniform vec3 uFocusPoint;
uniform float uRadius;
uniform float uContextWeight;
uniform float uBorder;
uniform float uBorderWidthPx;
uniform int uLens;
uniform float uPixelAngle;  // mm one pixel spans per mm of depth
uniform vec4 uBackground;
uniform float uOpacity[kMaxLayers];  // each layer's opacity, 0..1
uniform float uInnerOpacity;
uniform vec2 uInnerWindow;  // window, level in the CT's values

layout(location = 0) out vec4 oColor;

ivec2 gPixel;
vec3 gDir;
uvec4 gTexel[kMaxLayers];
vec4 gAcc;
float gFocusT = -1.0;
vec3 gAxis;                    // unit, eye -> focus point
float gDist[kMaxLayers];       // each layer's hit: mm from the hotspot (sphere or lens)
float gDistPerPx[kMaxLayers];  // how much that changes from pixel to pixel (capped)

float layerT(int i) { return uintBitsToFloat(gTexel[i].x); }
vec4 layerColor(int i) { return vec4(unpackHalf2x16(gTexel[i].y), unpackHalf2x16(gTexel[i].z)); }

void fetchLayer(int i) { gTexel[i] = texelFetch(uShaded, ivec3(gPixel, i), 0); }

// In uniform control flow (screen-space derivatives): every layer, hit or not.
void hotspotDistanceOf(int i) {
    float t = layerT(i);
    gDist[i] = hotspotDistance(uEye + t * gDir, uFocusPoint, gAxis, uLens != 0);
    float perPx = length(vec2(dFdxFine(gDist[i]), dFdyFine(gDist[i])));  // within 2x2 quads
    // Across a silhouette the neighbour lies on another surface: no slope beyond 4x grazing.
    gDistPerPx[i] = min(perPx, 4.0 * abs(t) * uPixelAngle);
}

int gFocusOrder[kMaxLayers];
float gFocusDepth[kMaxLayers];
int gFocusHits = 0;

// The focus surface hits, farthest first (of two at the same depth the earlier layer comes last,
// so that it shows, as the nearest did before), and the nearest one's t.
void nearestFocus(int i) {
    if (kLayerIsFocus[i] == 0 || kLayerKind[i] == kKindVolume) return;
    float t = layerT(i);
    if (t < 0.0) return;
    if (gFocusT < 0.0 || t < gFocusT) gFocusT = t;
    int k = gFocusHits++;
    while (k > 0 && gFocusDepth[k - 1] <= t) {
        gFocusOrder[k] = gFocusOrder[k - 1];
        gFocusDepth[k] = gFocusDepth[k - 1];
        --k;
    }
    gFocusOrder[k] = i;
    gFocusDepth[k] = t;
}

void blendFocus() {
    for (int k = 0; k < gFocusHits; ++k) {
        int i = gFocusOrder[k];
        float a = uOpacity[i];
        gAcc = a * vec4(layerColor(i).rgb, 1.0) + (1.0 - a) * gAcc;
    }
}

// A volume focus lies in front of every focus surface (it integrates up to the nearest): its
// premultiplied colour goes over them.
bool gVolumeFocus = false;  // a volume focus has a hit under the pixel

void volumeFocusOver(int i) {
    if (kLayerIsFocus[i] == 0 || kLayerKind[i] != kKindVolume || layerT(i) < 0.0) return;
    gVolumeFocus = true;
    vec4 c = layerColor(i);
    gAcc = c + (1.0 - c.a) * gAcc;  // it does not hide what lies behind its start: it is no surface
}

float gInnerT = -1.0;  // where the inner context still to be blended lies on the ray; -1: none
vec4 gInner;

// The inner context of this pixel, if any: premultiplied grey at uInnerOpacity.
void innerContext() {
    if (uHasFocusPoint == 0 || gFocusHits > 0 || gVolumeFocus) return;
    float t = innerContextDepth(uEye, gDir, uFocusPoint, gAxis, uRadius, uLens != 0);
    vec3 idx = lpsToFieldIndex(0, uEye + t * gDir);
    if (t < 0.0 || any(lessThan(idx, vec3(0.0))) || any(greaterThan(idx, uFieldDims[0] - 1.0))) return;
    float grey = windowGrey(fieldAtIndex(0, idx), uInnerWindow.x, uInnerWindow.y);
    gInner = uInnerOpacity * vec4(vec3(grey), 1.0);
    gInnerT = t;
}

void blendContext(int i) {
    if (kLayerIsFocus[i] != 0) return;
    float t = layerT(i);
    if (t < 0.0 || (gFocusT >= 0.0 && t > gFocusT)) return;
#if CV_INNER_CONTEXT
    // Only behind a context hit: it shows where the context was cleared, not beside the body.
    if (gInnerT >= 0.0 && t <= gInnerT) {
        gAcc = gInner + (1.0 - gInner.a) * gAcc;
        gInnerT = -1.0;
    }
#endif
    vec4 c = layerColor(i);
    float alpha = 1.0;
    float border = 1.0;
    if (uHasFocusPoint != 0) {
        alpha = contextAlpha(gDist[i], uRadius, uContextWeight, uintBitsToFloat(gTexel[i].w));
        border = borderScale(gDist[i], gDistPerPx[i], uRadius, uBorder, uBorderWidthPx);
    }
    alpha *= uOpacity[i];
    gAcc = alpha * vec4(c.rgb * border, c.a) + (1.0 - alpha * c.a) * gAcc;
}

#if CV_HAS_MESH_LAYERS
int gOrder[kMaxLayers];
float gDepth[kMaxLayers];
int gContexts = 0;

void sortContext(int i) {  // insertion sort, farthest first
    if (kLayerIsFocus[i] != 0 || layerT(i) < 0.0) return;
    int k = gContexts++;
    while (k > 0 && gDepth[k - 1] < layerT(i)) {
        gOrder[k] = gOrder[k - 1];
        gDepth[k] = gDepth[k - 1];
        --k;
    }
    gOrder[k] = i;
    gDepth[k] = layerT(i);
}
#endif

void main() {
    gPixel = ivec2(gl_FragCoord.xy);
    gDir = rayDirection(imageUv());
    gAcc = uBackground;
    gAxis = normalize(uFocusPoint - uEye);
    CV_EACH_LAYER(fetchLayer)
    CV_EACH_LAYER(hotspotDistanceOf)
    CV_EACH_LAYER(nearestFocus)
    blendFocus();
    CV_EACH_LAYER(volumeFocusOver)
#if CV_INNER_CONTEXT
    innerContext();
#endif
#if CV_HAS_MESH_LAYERS
    CV_EACH_LAYER(sortContext)
    for (int k = 0; k < gContexts; ++k) blendContext(gOrder[k]);
#else
    CV_EACH_LAYER_BACKWARDS(blendContext)
#endif
    oColor = gAcc;
}
