// A scalar field on the GPU: the CT (HU) or a segment's smoothed indicator, as an R16_SNORM 3D
// texture (value / gl::kSnorm16Max, linear filtering) with its brick maximum grid (mip level 0:
// bricks of kBrick^3 voxels; level kCoarseLevel: cells of kBrick * 2^kCoarseLevel voxels a side),
// and the uniforms of shaders/lib/fields.glsl that place it in LPS mm.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/Volume.h"
#include "render/gl/GlObjects.h"
#include "render/gl/ShaderConstants.h"
#include "render/gl/ShaderProgram.h"

namespace clearview::render {

class VolumeTexture {
  public:
    static constexpr int kBrick = gl::kBrick;              // voxels per brick side
    static constexpr int kCoarseLevel = gl::kCoarseLevel;  // the coarse cells' mip level

    // `scale` turns texels into field units (gl::kSnorm16Max for HU). With zeroOutside, samples
    // outside the grid read 0 (cropped indicators); otherwise the edge voxels continue (the CT).
    // `storage`: the field's texture made in advance by makeStorage() for the grid's dims, or none.
    // Throws GraphicsError when the grid exceeds GL_MAX_3D_TEXTURE_SIZE or GPU memory.
    VolumeTexture(const Volume& volume, double scale, bool zeroOutside, gl::Texture storage = {});
    // The immutable storage of a field of `dims` voxels, allocated, not filled; none when the dims
    // exceed GL_MAX_3D_TEXTURE_SIZE or the GPU has not the memory.
    static gl::Texture makeStorage(const std::array<int, 3>& dims);

    const Grid& grid() const { return grid_; }
    // Wall-clock milliseconds the constructor spent copying voxels to the GPU (allocation and
    // upload) and then on the brick maximum grid (computed on another thread during the upload:
    // what remained of it, the coarse levels and their upload).
    double uploadMs() const { return uploadMs_; }
    double brickMaximaMs() const { return brickMaximaMs_; }
    // Binds field and bricks as slot `slot` of lib/fields.glsl (element `slot` of uFields,
    // uBricks and the other per-slot uniform arrays), on texture units gl::fieldUnit(slot) and
    // gl::brickUnit(slot).
    void bind(const gl::ShaderProgram& program, int slot) const;
    // Binds the field alone on texture unit `unit` as sampler `name` (a copy on another field's
    // grid: the CT's prefiltered copy, uSmoothCt).
    void bindAs(const gl::ShaderProgram& program, const char* name, int unit) const;
    // The coarse cells' maxima (level kCoarseLevel of the brick grid, field units), kept in main
    // memory for the occupancy proxies (render/passes/Proxy.h), x fastest, and their grid's size.
    const std::vector<float>& coarseMaxima() const { return coarseMaxima_; }
    const std::array<int, 3>& coarseDims() const { return coarseDims_; }
    // Different for every texture made (what is derived from one may be kept by it).
    std::uint64_t serial() const { return serial_; }

  private:
    Grid grid_;
    double scale_;
    gl::Texture texture_;
    gl::Texture brickMax_;
    std::vector<float> coarseMaxima_;
    std::array<int, 3> coarseDims_{};
    std::uint64_t serial_;
    double uploadMs_ = 0, brickMaximaMs_ = 0;
};

// Highest value per brick of `brick`^3 voxels (times scale / gl::kSnorm16Max: field units), over
// the brick and a one-voxel apron, so that no trilinear sample inside a brick's cell exceeds it.
// `bricks` receives the grid's size (dims / brick, rounded up).
std::vector<float> brickMaxima(const Volume& volume, int brick, double scale,
                               std::array<int, 3>& bricks);
// The prefilter of the CT's smooth reconstruction on thick slices (docs/RENDERING.md, 4.2): a
// Gaussian of kSmoothingSigmaVoxels on each index axis, taps out to kSmoothingTaps voxels
// (weights normalised), edge voxels continued, rounded to int16. The grid is the volume's.
inline constexpr double kSmoothingSigmaVoxels = 0.6;
inline constexpr int kSmoothingTaps = 2;
Volume smoothingPrefilter(const Volume& volume);

// The next mip level of a maximum grid: each cell the highest of the 2x2x2 cells below it (the
// last cell of an odd size takes three). `dims` becomes the new level's size, max(d / 2, 1) as GL
// sizes mip levels.
std::vector<float> coarserMaxima(const std::vector<float>& fine, std::array<int, 3>& dims);

}  // namespace clearview::render
