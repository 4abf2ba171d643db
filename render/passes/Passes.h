// The passes of the ClearView pipeline (SPEC.md section 2), each with declared inputs and outputs
// that are named textures of LayerTargets:
//   ExtractionPass: volume + camera + layer iso-values -> position[i], normal[i]
//   CurvaturePass:  normal[i] -> curvature[i]
//   ProximityPass:  volume + position[i], normal[i] + focus iso-value -> proximity[i]
//   CompositePass:  all of them + hotspot and shading settings -> the caller's framebuffer
#pragma once

#include "render/Camera.h"
#include "render/Luts.h"
#include "render/VolumeTexture.h"
#include "render/passes/FullscreenPass.h"
#include "render/passes/LayerTargets.h"

namespace cv::render {

void setCameraUniforms(const gl::ShaderProgram& p, const CameraFrame& camera);

class ExtractionPass : public FullscreenPass {
public:
    ExtractionPass() : FullscreenPass("extract.frag") {}
    void run(const VolumeTexture& volume, const CameraFrame& camera, const ViewSettings& settings,
             LayerTargets& targets);
};

class CurvaturePass : public FullscreenPass {
public:
    CurvaturePass() : FullscreenPass("curvature.frag") {}
    void run(LayerTargets& targets);
};

class ProximityPass : public FullscreenPass {
public:
    ProximityPass() : FullscreenPass("proximity.frag") {}
    void run(const VolumeTexture& volume, const ViewSettings& settings, LayerTargets& targets);
};

class CompositePass : public FullscreenPass {
public:
    explicit CompositePass(const Luts& luts);
    // Draws the final premultiplied RGBA image into `framebuffer` over width x height pixels.
    void run(const CameraFrame& camera, const ViewSettings& settings, const LayerTargets& targets,
             GLuint framebuffer);

private:
    gl::Texture lutSkin_, lutBone_;
};

}  // namespace cv::render
