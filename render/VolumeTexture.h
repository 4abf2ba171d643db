// The CT volume on the GPU: an R16_SNORM 3D texture (HU / 32767, linear filtering) and the
// uniforms of shaders/lib/volume.glsl that place it in LPS mm.
#pragma once

#include "io/data/Volume.h"
#include "render/gl/GlObjects.h"
#include "render/gl/ShaderProgram.h"

namespace cv::render {

class VolumeTexture {
public:
    // Uploads the voxels. Throws GraphicsError when the grid exceeds GL_MAX_3D_TEXTURE_SIZE or
    // the GPU runs out of memory.
    explicit VolumeTexture(const Volume& volume);

    const Grid& grid() const { return grid_; }
    // Binds the texture to `unit` and sets uVolume, uDims, uLpsToIndex, uIndexGradToLps.
    void bind(const gl::ShaderProgram& program, GLuint unit) const;
    // Binds the brick maximum grid (uBrickMax) to `unit`, for empty-space skipping.
    void bindBricks(const gl::ShaderProgram& program, GLuint unit) const;

    static constexpr int kBrick = 8;  // voxels per brick side (shaders/extract.frag: kBrick)

private:
    Grid grid_;
    gl::Texture texture_;
    gl::Texture brickMax_;
};

}  // namespace cv::render
