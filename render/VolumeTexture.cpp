#include "render/VolumeTexture.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Parallel.h"
#include "render/gl/GlState.h"

namespace clearview::render {

namespace {

std::uint64_t nextSerial() {
    static std::atomic<std::uint64_t> next{1};
    return next++;
}

}  // namespace

// Separable: the window maximum along y of every column, then along x, then along z, so each voxel
// is read about (brick + 2) / brick times (a pass per brick with its apron reads (6/4)^3 = 3.4).
std::vector<float> brickMaxima(const Volume& v, int brick, double scale,
                               std::array<int, 3>& bricks) {
    const auto& d = v.grid.dims;
    for (int a = 0; a < 3; ++a)
        bricks[a] = (d[a] + brick - 1) / brick;
    const std::size_t bx = std::size_t(bricks[0]), by = std::size_t(bricks[1]),
                      bz = std::size_t(bricks[2]);
    auto window = [&](int b, int axis) {
        return std::pair{std::max(b * brick - 1, 0), std::min(b * brick + brick, d[axis] - 1)};
    };
    // Slice by slice, the slices shared out among the cores: for each row of bricks, the maximum
    // over its window of rows (whole rows at a time, which the compiler vectorises), then over
    // each brick's window along x; then along z.
    // Fresh memory of tens of MB, huge pages advised: page by page, first touching it cost more
    // than the maxima themselves (a repeated call on 512x512x600 voxels: 87 ms, and 33 ms so).
    std::vector<int16_t> alongY = freshVector<int16_t>(bx * by * std::size_t(d[2]), -32768);
    auto slices = [&](int kBegin, int kEnd) {
        std::vector<int16_t> rowMax(static_cast<std::size_t>(d[0]));
        for (int k = kBegin; k < kEnd; ++k)
            for (int bj = 0; bj < bricks[1]; ++bj) {
                const auto [j0, j1] = window(bj, 1);
                const int16_t* first = &v.voxels[v.grid.linearIndex(0, j0, k)];
                std::copy(first, first + d[0], rowMax.begin());
                for (int j = j0 + 1; j <= j1; ++j) {
                    const int16_t* row = &v.voxels[v.grid.linearIndex(0, j, k)];
                    for (int i = 0; i < d[0]; ++i)
                        rowMax[std::size_t(i)] = std::max(rowMax[std::size_t(i)], row[i]);
                }
                int16_t* out = &alongY[(std::size_t(k) * by + bj) * bx];
                for (int bi = 0; bi < bricks[0]; ++bi) {
                    const auto [i0, i1] = window(bi, 0);
                    out[bi] = *std::max_element(rowMax.begin() + i0, rowMax.begin() + i1 + 1);
                }
            }
    };
    // A thread per 16 Mi voxels at most: a small field is not worth starting one (a maximum per
    // voxel is far less work than the filters' voxels, which threadsFor() weighs).
    const int parts = int(std::clamp<std::size_t>(v.voxels.size() >> 24, 1, workerThreads()));
    parallelRanges(d[2], parts, [&](int k0, int k1, int) { slices(k0, k1); });
    std::vector<float> out = freshVector<float>(bx * by * bz);
    std::vector<int16_t> m(bx * by);
    for (int bk = 0; bk < bricks[2]; ++bk) {
        const auto [k0, k1] = window(bk, 2);
        std::fill(m.begin(), m.end(), int16_t(-32768));
        for (int k = k0; k <= k1; ++k) {
            const int16_t* in = &alongY[std::size_t(k) * by * bx];
            for (std::size_t n = 0; n < m.size(); ++n)
                m[n] = std::max(m[n], in[n]);
        }
        for (std::size_t n = 0; n < m.size(); ++n)
            out[std::size_t(bk) * by * bx + n] = float(m[n] / gl::kSnorm16Max * scale);
    }
    return out;
}

std::vector<float> coarserMaxima(const std::vector<float>& fine, std::array<int, 3>& dims) {
    const std::array<int, 3> f = dims;
    for (int a = 0; a < 3; ++a)
        dims[a] = std::max(f[a] / 2, 1);
    std::vector<float> out(
        static_cast<std::size_t>(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]), -1e30f);
    for (int k = 0; k < f[2]; ++k)
        for (int j = 0; j < f[1]; ++j)
            for (int i = 0; i < f[0]; ++i) {
                const int ci = std::min(i / 2, dims[0] - 1), cj = std::min(j / 2, dims[1] - 1),
                          ck = std::min(k / 2, dims[2] - 1);
                float& m = out[(std::size_t(ck) * dims[1] + cj) * dims[0] + ci];
                m = std::max(m, fine[(std::size_t(k) * f[1] + j) * f[0] + i]);
            }
    return out;
}

gl::Texture VolumeTexture::makeStorage(const std::array<int, 3>& dims) {
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSize);
    if (std::max({dims[0], dims[1], dims[2]}) > maxSize ||
        std::min({dims[0], dims[1], dims[2]}) < 1)
        return {};
    while (glGetError() != GL_NO_ERROR) {
    }
    gl::Texture t = gl::createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(t.id(), 1, GL_R16_SNORM, dims[0], dims[1], dims[2]);
    if (glGetError() != GL_NO_ERROR)
        return {};
    return t;
}

VolumeTexture::VolumeTexture(const Volume& volume, double scale, bool zeroOutside,
                             gl::Texture storage)
    : grid_(volume.grid), scale_(scale), serial_(nextSerial()) {
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSize);
    const auto& d = grid_.dims;
    if (d[0] > maxSize || d[1] > maxSize || d[2] > maxSize)
        throw GraphicsError("the volume (" + std::to_string(d[0]) + "x" + std::to_string(d[1]) +
                            "x" + std::to_string(d[2]) +
                            ") exceeds this GPU's 3D texture limit of " + std::to_string(maxSize));
    if (volume.voxels.size() != grid_.voxelCount())
        throw InputError("volume voxel count does not match its grid");
    while (glGetError() != GL_NO_ERROR) {
    }
    auto t0 = std::chrono::steady_clock::now();
    auto lap = [&t0] {
        const auto t = std::chrono::steady_clock::now();
        const double ms = std::chrono::duration<double, std::milli>(t - t0).count();
        t0 = t;
        return ms;
    };
    // The brick maxima are worked out on another core while the driver copies the voxels.
    std::array<int, 3> bricks{};
    std::future<std::vector<float>> maximaLater =
        std::async(std::launch::async, [&] { return brickMaxima(volume, kBrick, scale, bricks); });
    const gl::SavedPixelStore savedPixelStore;
    texture_ = std::move(storage);
    if (!texture_)
        texture_ = makeStorage(d);
    if (!texture_)
        throw GraphicsError("the GPU has not enough memory for this volume");
    glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
    glTextureSubImage3D(texture_.id(), 0, 0, 0, 0, d[0], d[1], d[2], GL_RED, GL_SHORT,
                        volume.voxels.data());
    glTextureParameteri(texture_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(texture_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    const GLint wrap = zeroOutside ? GL_CLAMP_TO_BORDER : GL_CLAMP_TO_EDGE;
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(texture_.id(), w, wrap);
    const float zero[4] = {0, 0, 0, 0};
    glTextureParameterfv(texture_.id(), GL_TEXTURE_BORDER_COLOR, zero);
    uploadMs_ = lap();

    // The brick maxima and, as mip levels, the maxima over 2x2x2 cells of the level below.
    std::vector<float> maxima = maximaLater.get();
    // GL gives a texture no more mip levels than its largest side has halvings: a small field (a
    // segment of a few voxels) gets empty bricks beyond its end along x, never sampled by a ray.
    if (const int least = 1 << kCoarseLevel; std::max({bricks[0], bricks[1], bricks[2]}) < least) {
        const std::size_t rows = std::size_t(bricks[1]) * std::size_t(bricks[2]);
        std::vector<float> padded(rows * std::size_t(least), -1e30f);
        for (std::size_t row = 0; row < rows; ++row)
            std::copy_n(&maxima[row * std::size_t(bricks[0])], bricks[0],
                        &padded[row * std::size_t(least)]);
        maxima = std::move(padded);
        bricks[0] = least;
    }
    brickMax_ = gl::createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(brickMax_.id(), kCoarseLevel + 1, GL_R32F, bricks[0], bricks[1], bricks[2]);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int level = 0; level <= kCoarseLevel; ++level) {
        if (level > 0)
            maxima = coarserMaxima(maxima, bricks);
        glTextureSubImage3D(brickMax_.id(), level, 0, 0, 0, bricks[0], bricks[1], bricks[2], GL_RED,
                            GL_FLOAT, maxima.data());
    }
    coarseMaxima_ = std::move(maxima);
    coarseDims_ = bricks;
    glTextureParameteri(brickMax_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    glTextureParameteri(brickMax_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    brickMaximaMs_ = lap();
    if (const GLenum err = glGetError(); err != GL_NO_ERROR)
        throw GraphicsError(err == GL_OUT_OF_MEMORY
                                ? "the GPU has not enough memory for this volume"
                                : "uploading the volume failed (GL error " + std::to_string(err) +
                                      ")");
}

void VolumeTexture::bindAs(const gl::ShaderProgram& p, const char* name, int unit) const {
    glBindTextureUnit(GLuint(unit), texture_.id());
    p.set(name, unit);
}

namespace {

using SmoothingKernel = std::array<double, 2 * kSmoothingTaps + 1>;

// One output voxel: the kernel over five inputs, summed in the kernel's order (the same sum, and
// so the same bits, whichever way the lines are walked).
double filtered(const SmoothingKernel& w, const double* const in[2 * kSmoothingTaps + 1],
                std::size_t i) {
    double r = 0;
    for (std::size_t t = 0; t < w.size(); ++t)
        r += w[t] * in[t][i];
    return r;
}

// The lines along `axis` of slices [o0, o1) of the other axes, each filtered by the kernel w in
// place, edge voxels continued. Along i a line is a row, copied out with its continued edges;
// along j and k the lines of one slice (of j for the k axis) are filtered together, a row of i at
// a time, so that every read and write runs along memory.
void filterLines(Volume& v, int axis, int o0, int o1, const SmoothingKernel& w) {
    const std::array<int, 3> d = v.grid.dims;
    const std::size_t row = std::size_t(d[0]);
    const int length = d[axis];
    if (axis == 0) {
        std::vector<double> line(row + std::size_t(2 * kSmoothingTaps));
        for (int o = o0; o < o1; ++o)
            for (int j = 0; j < d[1]; ++j) {
                int16_t* voxels = &v.voxels[v.grid.linearIndex(0, j, o)];
                for (int q = -kSmoothingTaps; q < length + kSmoothingTaps; ++q)
                    line[std::size_t(q + kSmoothingTaps)] = voxels[std::clamp(q, 0, length - 1)];
                const double* in[2 * kSmoothingTaps + 1];
                for (std::size_t t = 0; t < w.size(); ++t)
                    in[t] = &line[t];
                for (std::size_t i = 0; i < row; ++i)
                    voxels[i] = roundedVoxel(filtered(w, in, i));
            }
        return;
    }
    std::vector<double> rows(std::size_t(length) * row);  // the slice's rows along the axis
    for (int o = o0; o < o1; ++o) {
        auto start = [&](int q) {
            return axis == 1 ? v.grid.linearIndex(0, q, o) : v.grid.linearIndex(0, o, q);
        };
        for (int q = 0; q < length; ++q)
            std::copy_n(&v.voxels[start(q)], row, &rows[std::size_t(q) * row]);
        for (int q = 0; q < length; ++q) {
            const double* in[2 * kSmoothingTaps + 1];
            for (int t = -kSmoothingTaps; t <= kSmoothingTaps; ++t)
                in[t + kSmoothingTaps] = &rows[std::size_t(std::clamp(q + t, 0, length - 1)) * row];
            int16_t* out = &v.voxels[start(q)];
            for (std::size_t i = 0; i < row; ++i)
                out[i] = roundedVoxel(filtered(w, in, i));
        }
    }
}

}  // namespace

Volume smoothingPrefilter(const Volume& v) {
    SmoothingKernel w{};
    double sum = 0;
    for (int k = -kSmoothingTaps; k <= kSmoothingTaps; ++k)
        sum += w[std::size_t(k + kSmoothingTaps)] =
            std::exp(-0.5 * (k / kSmoothingSigmaVoxels) * (k / kSmoothingSigmaVoxels));
    for (double& x : w)
        x /= sum;
    Volume out = v.describedLike();
    out.grid = v.grid;
    out.voxels = v.voxels;
    // One axis at a time, in place (no copy of the volume beyond the output and a slice's rows
    // per thread); the slices of k (of j for the k axis) shared out among the cores.
    for (int axis = 0; axis < 3; ++axis)
        parallelFor(axis == 2 ? v.grid.dims[1] : v.grid.dims[2], out.voxels.size(),
                    [&out, &w, axis](int o0, int o1) { filterLines(out, axis, o0, o1, w); });
    return out;
}

void VolumeTexture::bind(const gl::ShaderProgram& p, int slot) const {
    const int unit = gl::fieldUnit(slot), bricksUnit = gl::brickUnit(slot);
    glBindTextureUnit(GLuint(unit), texture_.id());
    glBindTextureUnit(GLuint(bricksUnit), brickMax_.id());
    p.set(gl::uniformName("uFields", slot), unit);
    p.set(gl::uniformName("uBricks", slot), bricksUnit);
    p.set(gl::uniformName("uFieldDims", slot),
          gl::Vec3f{float(grid_.dims[0]), float(grid_.dims[1]), float(grid_.dims[2])});
    p.set(gl::uniformName("uFieldScale", slot), float(scale_));
    const Mat3 inv = inverse(grid_.indexToLpsMatrix());
    const Vec3 t = inv * (-grid_.origin);
    // Column-major mat4 of the affine LPS -> index.
    const gl::Mat4f lpsToIndex{{float(inv.m[0][0]), float(inv.m[1][0]), float(inv.m[2][0]), 0,
                                float(inv.m[0][1]), float(inv.m[1][1]), float(inv.m[2][1]), 0,
                                float(inv.m[0][2]), float(inv.m[1][2]), float(inv.m[2][2]), 0,
                                float(t.x), float(t.y), float(t.z), 1}};
    p.set(gl::uniformName("uFieldLpsToIndex", slot), lpsToIndex);
    p.set(gl::uniformName("uFieldGradToLps", slot), gl::mat3(transpose(inv)));  // M^-T
}

}  // namespace clearview::render
