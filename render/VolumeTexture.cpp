#include "render/VolumeTexture.h"

#include <string>

#include "io/data/Error.h"

namespace cv::render {

VolumeTexture::VolumeTexture(const Volume& volume) : grid_(volume.grid) {
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSize);
    const auto& d = grid_.dims;
    if (d[0] > maxSize || d[1] > maxSize || d[2] > maxSize)
        throw GraphicsError("the volume (" + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" +
                            std::to_string(d[2]) + ") exceeds this GPU's 3D texture limit of " +
                            std::to_string(maxSize));
    if (volume.voxels.size() != grid_.voxelCount())
        throw InputError("volume voxel count does not match its grid");
    while (glGetError() != GL_NO_ERROR) {
    }
    texture_ = gl::createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(texture_.id(), 1, GL_R16_SNORM, d[0], d[1], d[2]);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
    glTextureSubImage3D(texture_.id(), 0, 0, 0, 0, d[0], d[1], d[2], GL_RED, GL_SHORT,
                        volume.voxels.data());
    glTextureParameteri(texture_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(texture_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(texture_.id(), wrap, GL_CLAMP_TO_EDGE);
    if (const GLenum err = glGetError(); err != GL_NO_ERROR)
        throw GraphicsError(err == GL_OUT_OF_MEMORY
                                ? "the GPU has not enough memory for this volume"
                                : "uploading the volume failed (GL error " + std::to_string(err) + ")");
}

void VolumeTexture::bind(const gl::ShaderProgram& p, GLuint unit) const {
    glBindTextureUnit(unit, texture_.id());
    p.set("uVolume", int(unit));
    glProgramUniform3f(p.id(), p.location("uDims"), float(grid_.dims[0]), float(grid_.dims[1]),
                       float(grid_.dims[2]));
    const Mat3 m = grid_.indexToLpsMatrix();
    const Mat3 inv = inverse(m);
    const Vec3 t = inv * (-grid_.origin);
    // Column-major mat4 of the affine LPS -> index.
    const float lpsToIndex[16] = {float(inv.m[0][0]), float(inv.m[1][0]), float(inv.m[2][0]), 0,
                                  float(inv.m[0][1]), float(inv.m[1][1]), float(inv.m[2][1]), 0,
                                  float(inv.m[0][2]), float(inv.m[1][2]), float(inv.m[2][2]), 0,
                                  float(t.x),         float(t.y),         float(t.z),         1};
    glProgramUniformMatrix4fv(p.id(), p.location("uLpsToIndex"), 1, GL_FALSE, lpsToIndex);
    const Mat3 g = transpose(inv);  // M^-T
    const float gradToLps[9] = {float(g.m[0][0]), float(g.m[1][0]), float(g.m[2][0]),
                                float(g.m[0][1]), float(g.m[1][1]), float(g.m[2][1]),
                                float(g.m[0][2]), float(g.m[1][2]), float(g.m[2][2])};
    glProgramUniformMatrix3fv(p.id(), p.location("uIndexGradToLps"), 1, GL_FALSE, gradToLps);
}

}  // namespace cv::render
