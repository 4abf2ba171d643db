#include "reference/ReferenceRenderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "core/MeshTopology.h"
#include "core/NoData.h"
#include "core/Volume.h"
#include "reference/Shading.h"
#include "render/Camera.h"
#include "render/Clipping.h"
#include "render/ScreenScale.h"
#include "render/TransferFunction.h"
#include "render/VolumeTexture.h"
#include "render/passes/LayerPlan.h"

namespace clearview::render::reference {

namespace {

// A field as the GPU samples it: trilinear between voxel centres, texel = value / kVoxelMax *
// scale, clamped to the edge voxels (the CT) or 0 outside the grid (cropped indicators).
struct Field {
    const Volume* v = nullptr;
    double scale = 1;
    bool zeroOutside = false;
    Mat3 toIndex;  // LPS -> index (linear part)

    explicit Field(const Volume* volume, double s, bool zero)
        : v(volume),
          scale(s),
          zeroOutside(zero),
          toIndex(inverse(volume->grid.indexToLpsMatrix())) {}

    Vec3 index(Vec3 lps) const { return toIndex * (lps - v->grid.origin); }
    double texel(int i, int j, int k) const {
        const auto& d = v->grid.dims;
        if (zeroOutside && (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]))
            return 0;
        i = std::clamp(i, 0, d[0] - 1);
        j = std::clamp(j, 0, d[1] - 1);
        k = std::clamp(k, 0, d[2] - 1);
        return v->voxels[v->grid.linearIndex(i, j, k)] / kIndicatorOne * scale;
    }
    double atIndex(Vec3 p) const {
        const int i0 = int(std::floor(p.x)), j0 = int(std::floor(p.y)), k0 = int(std::floor(p.z));
        const double fx = p.x - i0, fy = p.y - j0, fz = p.z - k0;
        double r = 0;
        for (int n = 0; n < 8; ++n) {
            const int di = n & 1, dj = (n >> 1) & 1, dk = (n >> 2) & 1;
            r += (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz) *
                 texel(i0 + di, j0 + dj, k0 + dk);
        }
        return r;
    }
    double at(Vec3 lps) const { return atIndex(index(lps)); }
    // The CT prefiltered for thick slices (docs/RENDERING.md, 4.2): a normalised Gaussian of
    // kSmoothingSigmaVoxels out to kSmoothingTaps voxels on each axis, edge voxels continued, in
    // double precision (the GL passes round it to int16).
    std::vector<double> smooth;
    void prefilter() {
        const auto& d = v->grid.dims;
        std::vector<double> w;
        double sum = 0;
        for (int k = -kSmoothingTaps; k <= kSmoothingTaps; ++k) {
            w.push_back(std::exp(-0.5 * k * k / (kSmoothingSigmaVoxels * kSmoothingSigmaVoxels)));
            sum += w.back();
        }
        smooth.assign(v->voxels.begin(), v->voxels.end());
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<double> out(smooth.size());
            for (int k = 0; k < d[2]; ++k)
                for (int j = 0; j < d[1]; ++j)
                    for (int i = 0; i < d[0]; ++i) {
                        std::array<int, 3> q{i, j, k};
                        const int at = q[std::size_t(axis)];
                        double r = 0;
                        for (int t = -kSmoothingTaps; t <= kSmoothingTaps; ++t) {
                            q[std::size_t(axis)] = std::clamp(at + t, 0, d[axis] - 1);
                            r += w[std::size_t(t + kSmoothingTaps)] / sum *
                                 smooth[v->grid.linearIndex(q[0], q[1], q[2])];
                        }
                        out[v->grid.linearIndex(i, j, k)] = r;
                    }
            smooth = std::move(out);
        }
    }
    double smoothTexel(int i, int j, int k) const {
        const auto& d = v->grid.dims;
        return smooth[v->grid.linearIndex(std::clamp(i, 0, d[0] - 1), std::clamp(j, 0, d[1] - 1),
                                          std::clamp(k, 0, d[2] - 1))] /
               kIndicatorOne * scale;
    }
    // The cubic B-spline approximation over the 64 voxels about p (shaders/lib/fields.glsl,
    // bsplineOf), of the voxels or (smoothed, the CT) of their prefiltered copy.
    double bsplineAtIndex(Vec3 p, bool smoothed = false) const {
        const int i0 = int(std::floor(p.x)), j0 = int(std::floor(p.y)), k0 = int(std::floor(p.z));
        auto weights = [](double a) {
            return std::array<double, 4>{
                (1 - a) * (1 - a) * (1 - a) / 6, (4 - 6 * a * a + 3 * a * a * a) / 6,
                (1 + 3 * a + 3 * a * a - 3 * a * a * a) / 6, a * a * a / 6};
        };
        const auto wx = weights(p.x - i0), wy = weights(p.y - j0), wz = weights(p.z - k0);
        double r = 0;
        for (int c = 0; c < 4; ++c)
            for (int b = 0; b < 4; ++b)
                for (int a = 0; a < 4; ++a)
                    r += wx[a] * wy[b] * wz[c] *
                         (smoothed ? smoothTexel(i0 - 1 + a, j0 - 1 + b, k0 - 1 + c)
                                   : texel(i0 - 1 + a, j0 - 1 + b, k0 - 1 + c));
        return r;
    }
    Vec3 normal(Vec3 lps, Vec3 V, bool smoothed = false) const {
        const Vec3 p = index(lps);
        // smooth: the CT's smooth reconstruction, the B-spline of its prefiltered copy (4.2).
        auto value = [&](Vec3 q) { return smoothed ? bsplineAtIndex(q, true) : atIndex(q); };
        const Vec3 g{value(p + Vec3{1, 0, 0}) - value(p - Vec3{1, 0, 0}),
                     value(p + Vec3{0, 1, 0}) - value(p - Vec3{0, 1, 0}),
                     value(p + Vec3{0, 0, 1}) - value(p - Vec3{0, 0, 1})};
        const Vec3 grad = transpose(toIndex) * (0.5 * g);
        if (length(grad) < 1e-9)
            return V;
        const Vec3 N = -normalize(grad);
        return dot(N, V) < 0 ? -N : N;
    }
};

struct Hit {
    bool hit = false;
    Vec3 p;
    double t = -1;
    Vec3 n;               // surfaces, meshes
    bool cut = false;     // surfaces: on a cut face (the crop, a clip plane or the CT's edge)
    bool inside = false;  // meshes: the nearest hit kept is a closed mesh's inside (a back face)
    Rgb color{};          // volume layers: premultiplied
    double alpha = 0;
};

// A ray-cast surface hit at p, t mm along the ray; its normal and cut are filled in later.
Hit surfaceHit(Vec3 p, double t) {
    Hit h;
    h.hit = true;
    h.p = p;
    h.t = t;
    return h;
}

// Where one ray crosses the slabs of no data: (enter, leave) in mm, enter > leave where it does
// not cross one.
using RaySlabs = std::vector<std::pair<double, double>>;

RaySlabs raySlabs(const std::vector<NoDataSlab>& slabs, Vec3 eye, Vec3 dir) {
    RaySlabs out;
    for (const NoDataSlab& s : slabs) {
        const double z0 = dot(s.normal, eye), rate = dot(s.normal, dir);
        if (std::abs(rate) < 1e-9) {
            const bool within = z0 > s.fromMm && z0 < s.toMm;
            out.emplace_back(within ? -1e30 : 1.0, within ? 1e30 : -1.0);
        } else {
            const double a = (s.fromMm - z0) / rate, b = (s.toMm - z0) / rate;
            out.emplace_back(std::min(a, b), std::max(a, b));
        }
    }
    return out;
}

// A step of a march from prev (below the iso-value up to there) to next: a step that reaches a
// slab of no data samples its near side first, then goes on from its far side.
void avoidNoData(const RaySlabs& slabs, double& prev, double& next) {
    for (const auto& [enter, leave] : slabs)
        if (enter < leave && leave > prev && enter < next) {
            if (prev < enter) {
                next = std::min(next, enter);
            } else {
                prev = leave;
                next = leave;
            }
        }
}

// First t in [ta, tb] where the field reaches iso (the GL pass's march without skipping), never
// sampling no data.
std::optional<double> march(const Field& f, double iso, Vec3 eye, Vec3 dir, double ta, double tb,
                            double stepVoxels, const RaySlabs& noData) {
    const Vec3 d = f.toIndex * dir;
    const double dt = stepVoxels / std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    double tPrev = ta, t = ta;
    avoidNoData(noData, tPrev, t);
    double v = f.at(eye + t * dir);
    while (true) {
        if (v >= iso) {
            double a = tPrev, b = t;
            for (int n = 0; n < 6 && b > a; ++n) {
                const double m = 0.5 * (a + b);
                (f.at(eye + m * dir) >= iso ? b : a) = m;
            }
            return b;
        }
        if (t >= tb)
            return std::nullopt;
        double prev = t, next = std::min(t + dt, tb);
        avoidNoData(noData, prev, next);
        if (prev >= tb)
            return std::nullopt;
        tPrev = prev;
        t = next;
        v = f.at(eye + t * dir);
    }
}

Hit integrate(const Field& ct, const TransferFunction& tf, Vec3 eye, Vec3 dir, double ta, double tb,
              double stepVoxels, const std::vector<NoDataSlab>& noData) {
    const Vec3 d = ct.toIndex * dir;
    const double dt = stepVoxels / std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    Hit h;
    double acc[4] = {0, 0, 0, 0};
    for (double t = ta; t < tb && acc[3] < 0.99; t += dt) {
        if (inNoData(noData, eye + t * dir))
            continue;
        const auto c = tf.at(ct.at(eye + t * dir));
        const double a =
            1 - std::pow(1 - std::clamp(double(c[3]), 0.0, 0.999), std::min(dt, tb - t));
        for (int k = 0; k < 3; ++k)
            acc[k] += (1 - acc[3]) * c[std::size_t(k)] * a;
        acc[3] += (1 - acc[3]) * a;
        if (!h.hit && acc[3] > 0.02) {
            h.hit = true;
            h.t = t;
            h.p = eye + t * dir;
        }
    }
    h.color = {acc[0], acc[1], acc[2]};
    h.alpha = acc[3];
    return h;
}

// Nearest triangle hit (Moller-Trumbore) among the points `kept` keeps. `outward` turns the
// normals out of a closed mesh (outwardNormalSign; 0 for an open one): a hit whose normal
// then faces away from the eye is on the mesh's inside.
template <typename Kept>
Hit intersectMesh(const Mesh& m, int outward, Vec3 eye, Vec3 dir, Kept kept) {
    Hit best;
    for (const auto& tri : m.triangles) {
        const Vec3 a = m.vertices[tri[0]], b = m.vertices[tri[1]], c = m.vertices[tri[2]];
        const Vec3 e1 = b - a, e2 = c - a, pv = cross(dir, e2);
        const double det = dot(e1, pv);
        if (std::abs(det) < 1e-12)
            continue;
        const Vec3 tv = eye - a;
        const double u = dot(tv, pv) / det;
        if (u < 0 || u > 1)
            continue;
        const Vec3 qv = cross(tv, e1);
        const double w = dot(dir, qv) / det;
        if (w < 0 || u + w > 1)
            continue;
        const double t = dot(e2, qv) / det;
        if (t <= 0 || (best.hit && t >= best.t) || !kept(eye + t * dir))
            continue;
        best.hit = true;
        best.t = t;
        best.p = eye + t * dir;
        Vec3 n = normalize(m.normals[tri[0]] * (1 - u - w) + m.normals[tri[1]] * u +
                           m.normals[tri[2]] * w);
        if (length(n) == 0)
            n = -dir;
        best.inside = outward != 0 && dot(double(outward) * n, -dir) < 0;
        best.n = dot(n, -dir) < 0 ? -n : n;
    }
    return best;
}

}  // namespace

RgbaImage renderFrame(const Scene& scene, const ViewSettings& s, int W, int H, const Luts& luts) {
    Field ct(scene.ct, kVoxelMax, false);
    const CameraFrame cam = makeCamera(s.camera, scene.ct->grid, W, H);
    const std::size_t L = s.layers.size();
    std::vector<Field> fields;
    std::vector<std::optional<TransferFunction>> tfs(L);
    std::vector<std::size_t> fieldOf(L, 0);
    for (std::size_t i = 0; i < L; ++i) {
        const Layer& l = s.layers[i];
        if (l.source == LayerSource::Segment) {
            fields.emplace_back(scene.fields.at(l.key()), 1.0, true);
            fieldOf[i] = fields.size();  // 0 is the CT
        }
        // A mesh focus given its field (seg::meshIndicator) is a target of distance importance.
        if (l.source == LayerSource::Mesh && l.role == LayerRole::Focus &&
            scene.fields.count(meshFieldKey(l))) {
            fields.emplace_back(scene.fields.at(meshFieldKey(l)), 1.0, true);
            fieldOf[i] = fields.size();
        }
        if (l.source == LayerSource::Volume)
            tfs[i] = scene.transfers.at(l.transferFunction);
    }
    auto fieldFor = [&](std::size_t i) -> const Field& {
        return fieldOf[i] == 0 ? ct : fields[fieldOf[i] - 1];
    };
    auto iso = [&](std::size_t i) {
        return s.layers[i].source == LayerSource::Iso ? s.layers[i].isoHu : 0.5;
    };
    // Proximity targets: ray-cast focus surfaces, and mesh foci with a field.
    auto target = [&](std::size_t i) {
        const Layer& l = s.layers[i];
        return l.role == LayerRole::Focus &&
               (l.source == LayerSource::Iso || l.source == LayerSource::Segment ||
                (l.source == LayerSource::Mesh && fieldOf[i] > 0));
    };

    const bool smoothCt = s.smoothThickSlices && scene.ct->grid.hasThickSlices();
    if (smoothCt)
        ct.prefilter();
    const std::vector<NoDataSlab> noData = noDataSlabs(*scene.ct);

    // Stage 1 per pixel.
    std::vector<int> outward(L, 0);  // closed meshes: the sign that turns their normals out
    for (std::size_t i = 0; i < L; ++i)
        if (s.layers[i].source == LayerSource::Mesh)
            outward[i] = outwardNormalSign(*scene.meshes.at(s.layers[i].key()));
    std::vector<Hit> hits(std::size_t(W) * H * L);
    auto hitAt = [&](int x, int y, std::size_t i) -> Hit& {
        return hits[(std::size_t(y) * W + x) * L + i];
    };
    const Grid& g = scene.ct->grid;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            // Pixel (x, y) counted from the top; the GL passes see row H-1-y at the same height.
            const Vec3 dir = cam.rayDirection(x + 0.5, y + 0.5, W, H);
            const Vec3 o = ct.index(cam.eye), d = ct.toIndex * dir;
            double t0 = 0, t1 = 1e300;
            for (int a = 0; a < 3; ++a) {
                const double dd = std::abs(d[a]) < 1e-12 ? 1e-12 : d[a];
                double ta = (0 - o[a]) / dd, tb = (g.dims[a] - 1 - o[a]) / dd;
                if (ta > tb)
                    std::swap(ta, tb);
                t0 = std::max(t0, ta);
                t1 = std::min(t1, tb);
            }
            // The entry face: the hull's, then the crop box's and the clip planes' (outward
            // normals).
            Vec3 entry = -dir;
            {
                double tHull = 0;
                for (int a = 0; a < 3; ++a) {
                    const double dd = std::abs(d[a]) < 1e-12 ? 1e-12 : d[a];
                    const double ta = std::min((0 - o[a]) / dd, (g.dims[a] - 1 - o[a]) / dd);
                    if (ta > tHull) {
                        tHull = ta;
                        Vec3 n{};
                        n[a] = d[a] > 0 ? -1 : 1;
                        entry = normalize(transpose(ct.toIndex) * n);
                    }
                }
            }
            // Narrows [a, b] to the crop box and the clip planes; e becomes the face entered by.
            auto narrowToCut = [&](double& lo, double& hi, Vec3& face) {
                if (s.cropLps) {
                    for (int a = 0; a < 3; ++a) {
                        const double dd = std::abs(dir[a]) < 1e-12 ? 1e-12 : dir[a];
                        const double ta = (s.cropLps->min[a] - cam.eye[a]) / dd,
                                     tb = (s.cropLps->max[a] - cam.eye[a]) / dd;
                        if (std::min(ta, tb) > lo) {
                            lo = std::min(ta, tb);
                            face = Vec3{};
                            face[a] = dir[a] > 0 ? -1 : 1;
                        }
                        hi = std::min(hi, std::max(ta, tb));
                    }
                }
                for (const ClipPlane& c : activeClipPlanes(s, cam)) {
                    const double side = dot(c.normal, cam.eye - c.point), rate = dot(c.normal, dir);
                    if (std::abs(rate) < 1e-9) {
                        if (side < 0)
                            hi = -1;
                    } else if (rate > 0) {
                        if (-side / rate > lo) {
                            lo = -side / rate;
                            face = -c.normal;
                        }
                    } else {
                        hi = std::min(hi, -side / rate);
                    }
                }
            };
            narrowToCut(t0, t1, entry);
            // Meshes are cut by the crop box and the clip planes alone. Where the nearest hit kept
            // is a closed mesh's inside, the ray came in through the cut: the cap is where it
            // entered what is kept, a cut face (as shaders/mesh.frag).
            for (std::size_t i = 0; i < L; ++i)
                if (s.layers[i].source == LayerSource::Mesh) {
                    Hit& h = hitAt(x, y, i);
                    h = intersectMesh(*scene.meshes.at(s.layers[i].key()), outward[i], cam.eye, dir,
                                      [&](Vec3 p) { return insideCut(s, cam, p); });
                    double ca = 0, cb = 1e300;
                    Vec3 ce = -dir;
                    if (h.inside && (narrowToCut(ca, cb, ce), ca > 0)) {
                        h.t = ca;
                        h.p = cam.eye + ca * dir;
                        h.n = dot(ce, dir) > 0 ? -ce : ce;
                        h.cut = true;
                    }
                }
            if (t0 > t1)
                continue;
            const double spanStart = t0;
            const RaySlabs onRay = raySlabs(noData, cam.eye, dir);
            double tStart = t0;
            int pendingVolume = -1;
            double volumeStart = 0;
            for (std::size_t i = 0; i < L; ++i) {
                const Layer& l = s.layers[i];
                if (l.role == LayerRole::Focus || l.source == LayerSource::Mesh)
                    continue;
                if (l.source == LayerSource::Volume) {
                    pendingVolume = int(i);
                    volumeStart = tStart;
                    continue;
                }
                const auto t =
                    march(fieldFor(i), iso(i), cam.eye, dir, tStart, t1, s.stepVoxels, onRay);
                if (!t)
                    continue;
                hitAt(x, y, i) = surfaceHit(cam.eye + *t * dir, *t);
                if (pendingVolume >= 0) {
                    hitAt(x, y, std::size_t(pendingVolume)) =
                        integrate(ct, *tfs[std::size_t(pendingVolume)], cam.eye, dir, volumeStart,
                                  *t, s.stepVoxels, noData);
                    pendingVolume = -1;
                }
                tStart = *t;
            }
            double nearestFocus = t1;
            for (std::size_t i = 0; i < L; ++i) {
                const Layer& l = s.layers[i];
                if (l.role != LayerRole::Focus || l.source == LayerSource::Mesh ||
                    l.source == LayerSource::Volume)
                    continue;
                const auto t =
                    march(fieldFor(i), iso(i), cam.eye, dir, tStart, t1, s.stepVoxels, onRay);
                if (!t)
                    continue;
                hitAt(x, y, i) = surfaceHit(cam.eye + *t * dir, *t);
                nearestFocus = std::min(nearestFocus, *t);
            }
            for (std::size_t i = 0; i < L;
                 ++i)  // a volume focus: from the last context hit to the nearest focus surface
                if (s.layers[i].role == LayerRole::Focus &&
                    s.layers[i].source == LayerSource::Volume)
                    hitAt(x, y, i) = integrate(ct, *tfs[i], cam.eye, dir, tStart, nearestFocus,
                                               s.stepVoxels, noData);
            if (pendingVolume >= 0)
                hitAt(x, y, std::size_t(pendingVolume)) =
                    integrate(ct, *tfs[std::size_t(pendingVolume)], cam.eye, dir, volumeStart,
                              nearestFocus, s.stepVoxels, noData);
            for (std::size_t i = 0; i < L; ++i) {
                Hit& h = hitAt(x, y, i);
                if (h.hit && (s.layers[i].source == LayerSource::Iso ||
                              s.layers[i].source == LayerSource::Segment)) {
                    const Vec3 V = normalize(cam.eye - h.p);
                    h.cut = spanStart > 0 && std::abs(h.t - spanStart) < 1e-3;
                    Vec3 face = entry;  // a slab of no data's far side is a cut face too
                    for (std::size_t k = 0; k < onRay.size(); ++k)
                        if (onRay[k].first < onRay[k].second &&
                            std::abs(h.t - onRay[k].second) < 1e-3) {
                            h.cut = true;
                            face = noData[k].normal;
                        }
                    const bool smooth = smoothCt && fieldOf[i] == 0 && !h.cut;
                    h.n = h.cut ? (dot(face, V) < 0 ? -face : face)
                                : fieldFor(i).normal(h.p, V, smooth);
                }
            }
        }

    // Curvature (or a volume layer's colour high-pass) and proximity.
    auto vecOf = [&](int x, int y, std::size_t i, Vec3& v) {
        if (x < 0 || y < 0 || x >= W || y >= H)
            return false;
        const Hit& h = hitAt(x, y, i);
        if (!h.hit)
            return false;
        v = s.layers[i].source == LayerSource::Volume ? Vec3{h.color[0], h.color[1], h.color[2]}
                                                      : h.n;
        return s.layers[i].source != LayerSource::Volume || h.alpha > 0;
    };
    int focusSurface = -1;
    for (std::size_t i = 0; i < L && focusSurface < 0; ++i)
        if (target(i))
            focusSurface = int(i);

    auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H; };
    double proximityStep = 1e30;  // half the finest voxel of the focus surfaces' fields
    for (std::size_t i = 0; i < L; ++i)
        if (target(i)) {
            const Vec3 sp = fieldFor(i).v->grid.spacing;
            proximityStep = std::min(proximityStep, 0.5 * std::min({sp.x, sp.y, sp.z}));
        }
    const Vec3 axis = normalize(s.focusPoint - cam.eye);
    const bool lens = s.hotspotShape == HotspotShape::Lens;
    auto distanceOf = [&](Vec3 p) { return hotspotDistance(p, s.focusPoint, axis, lens); };
    const double pixelAngle = 2 * cam.tanHalfY / H;
    const Vec3 light = lightPosition(cam, s.lightAzimuthDeg, s.lightElevationDeg, s.lightOffsetMm);

    RgbaImage img;
    img.width = W;
    img.height = H;
    img.pixels.resize(std::size_t(W) * H * 4);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            int focus = -1;
            for (std::size_t i = 0; i < L; ++i)
                if (s.layers[i].role == LayerRole::Focus &&
                    s.layers[i].source != LayerSource::Volume && hitAt(x, y, i).hit &&
                    (focus < 0 || hitAt(x, y, i).t < hitAt(x, y, std::size_t(focus)).t))
                    focus = int(i);
            auto shade = [&](std::size_t i) {
                const Hit& h = hitAt(x, y, i);
                if (h.cut) {  // the CT's grey value half a voxel behind the face, unlit
                    const Vec3 inward = normalize(h.p - cam.eye);
                    const double hu =
                        ct.atIndex(ct.index(h.p) + 0.5 * normalize(ct.toIndex * inward));
                    const double grey =
                        saturate((hu - (s.cutLevel - 0.5 * std::max(s.cutWindow, 1.0))) /
                                 std::max(s.cutWindow, 1.0));
                    return Rgb{grey, grey, grey};
                }
                const Vec3 V = normalize(cam.eye - h.p), Lv = normalize(light - h.p);
                const Layer& l = s.layers[i];
                const Rgb albedo{l.color[0], l.color[1], l.color[2]};
                switch (l.shader) {
                    case SurfaceShader::Skin:
                        return shadeSkin(luts.skin, h.n, V, Lv);
                    case SurfaceShader::Bone:
                        return shadeBone(luts.bone, h.n, V, Lv);
                    case SurfaceShader::Diffuse:
                        return shadeDiffuse(albedo, s.ambient, h.n, Lv);
                    case SurfaceShader::Gooch:
                        return shadeGooch(albedo, h.n, Lv);
                }
                return Rgb{};
            };
            const double bgA = s.transparentBackground ? 0 : 1;
            double acc[4] = {s.background[0] * bgA, s.background[1] * bgA, s.background[2] * bgA,
                             bgA};
            // The focus surface hits from farthest to nearest, each over what lies behind it by
            // its layer's opacity (at 1 the nearest hides the rest); of two at one depth the
            // earlier layer comes last, so that it shows.
            std::vector<std::size_t> focusHits;
            for (std::size_t i = 0; i < L; ++i)
                if (s.layers[i].role == LayerRole::Focus &&
                    s.layers[i].source != LayerSource::Volume && hitAt(x, y, i).hit)
                    focusHits.push_back(i);
            std::sort(focusHits.begin(), focusHits.end(), [&](std::size_t a, std::size_t b) {
                const double ta = hitAt(x, y, a).t, tb = hitAt(x, y, b).t;
                return ta != tb ? ta > tb : a > b;
            });
            for (std::size_t i : focusHits) {
                const Rgb c = shade(i);
                const double o = s.layers[i].opacity;
                for (int k = 0; k < 3; ++k)
                    acc[k] = o * c[std::size_t(k)] + (1 - o) * acc[k];
                acc[3] = o + (1 - o) * acc[3];
            }
            for (std::size_t i = 0; i < L;
                 ++i)  // a volume focus over the focus surfaces, premultiplied
                if (s.layers[i].role == LayerRole::Focus &&
                    s.layers[i].source == LayerSource::Volume && hitAt(x, y, i).hit) {
                    const Hit& h = hitAt(x, y, i);
                    for (int k = 0; k < 3; ++k)
                        acc[k] = h.color[std::size_t(k)] + (1 - h.alpha) * acc[k];
                    acc[3] = h.alpha + (1 - h.alpha) * acc[3];
                }
            std::vector<std::size_t> contexts;
            // Layers occlude by depth: a context hit behind the nearest focus hit is hidden.
            for (std::size_t i = 0; i < L; ++i)
                if (s.layers[i].role == LayerRole::Context && hitAt(x, y, i).hit &&
                    (focus < 0 || hitAt(x, y, i).t <= hitAt(x, y, std::size_t(focus)).t))
                    contexts.push_back(i);
            std::stable_sort(contexts.begin(), contexts.end(), [&](std::size_t a, std::size_t b) {
                return hitAt(x, y, a).t > hitAt(x, y, b).t;
            });
            for (std::size_t i : contexts) {
                const Hit& h = hitAt(x, y, i);
                const bool volumeLayer = s.layers[i].source == LayerSource::Volume;
                double alpha = 1, border = 1;
                if (s.hasFocusPoint) {
                    // View distance's importance, and distance's where the march meets no focus.
                    auto alongTheView = [&]() -> double {
                        return h.cut       ? 0
                               : focus < 0 ? 1
                                           : std::abs(hitAt(x, y, std::size_t(focus)).t - h.t) /
                                                 s.distanceScaleMm;
                    };
                    double I = 0;
                    if (s.importance == ImportanceMode::Curvature || volumeLayer) {
                        I = umbrellaCurvature(
                            [&](int qx, int qy, Vec3& n) { return vecOf(qx, qy, i, n); }, inside, x,
                            y, curvatureScalePx(H));
                    } else if (s.importance == ImportanceMode::Distance) {
                        std::optional<double> dn;
                        if (focusSurface >= 0 && s.layers[i].source != LayerSource::Volume &&
                            !h.cut) {
                            // Into the context along -N to the first point inside any focus
                            // surface, within the CT and the cut.
                            auto inFocus = [&](Vec3 p) {
                                for (std::size_t f = 0; f < L; ++f)
                                    if (target(f) && fieldFor(f).at(p) >= iso(f))
                                        return true;
                                return false;
                            };
                            double tPrev = 0;
                            for (double t = proximityStep;
                                 t <= s.maxProximityMm + 0.5 * proximityStep; t += proximityStep) {
                                const Vec3 q = h.p - t * h.n, idx = ct.index(q);
                                bool outside = !insideCut(s, cam, q) || inNoData(noData, q);
                                for (int a = 0; a < 3; ++a)
                                    outside |= idx[a] < -0.5 || idx[a] > g.dims[a] - 0.5;
                                if (outside)
                                    break;
                                if (inFocus(q)) {
                                    double a = tPrev, b = t;
                                    for (int n = 0; n < 6; ++n) {
                                        const double m = 0.5 * (a + b);
                                        (inFocus(h.p - m * h.n) ? b : a) = m;
                                    }
                                    dn = b;
                                    break;
                                }
                                tPrev = t;
                            }
                        }
                        // Without a focus along -N, the one this pixel sees along the view.
                        I = h.cut ? 0 : dn ? *dn / s.distanceScaleMm : alongTheView();
                    } else {
                        I = alongTheView();
                    }
                    const double dist = distanceOf(h.p);
                    alpha = contextAlpha(dist, s.radiusMm, s.contextWeight, I);
                    // How dist changes from pixel to pixel on this layer: the GPU's fine
                    // derivatives, differences within 2x2 quads of GL's rows (counted from the
                    // bottom), capped at a fourfold grazing slope; a miss beside it has no slope.
                    auto across = [&](int ax, int ay, int bx, int by) {
                        const Hit &a = hitAt(ax, ay, i), &b = hitAt(bx, by, i);
                        return a.hit && b.hit ? std::abs(distanceOf(b.p) - distanceOf(a.p)) : 1e30;
                    };
                    const int x0 = x & ~1, glRow0 = (H - 1 - y) & ~1;
                    const int yLow = H - 1 - glRow0, yHigh = H - 1 - (glRow0 + 1);
                    const double dx = x0 + 1 < W ? across(x0, y, x0 + 1, y) : 0;
                    const double dy = yHigh >= 0 ? across(x, yLow, x, yHigh) : 0;
                    const double perPx = std::min(std::hypot(dx, dy), 4 * h.t * pixelAngle);
                    border = borderScale(dist, perPx, s.radiusMm, s.border, borderWidthPx(H));
                }
                alpha *= s.layers[i].opacity;
                if (volumeLayer) {
                    for (int k = 0; k < 3; ++k)
                        acc[k] = alpha * h.color[std::size_t(k)] * border +
                                 (1 - alpha * h.alpha) * acc[k];
                    acc[3] = alpha * h.alpha + (1 - alpha * h.alpha) * acc[3];
                } else {
                    const Rgb c = shade(i);
                    for (int k = 0; k < 3; ++k)
                        acc[k] = alpha * c[std::size_t(k)] * border + (1 - alpha) * acc[k];
                    acc[3] = alpha + (1 - alpha) * acc[3];
                }
            }
            uint8_t* out = img.at(x, y);
            const int a8 = int(std::lround(std::clamp(acc[3], 0.0, 1.0) * 255));
            for (int k = 0; k < 3; ++k) {
                const int c8 = int(std::lround(std::clamp(acc[k], 0.0, 1.0) * 255));
                out[k] = uint8_t(
                    (a8 == 255 || a8 == 0) ? c8 : std::min(255L, std::lround(c8 * 255.0 / a8)));
            }
            out[3] = uint8_t(a8);
        }
    return img;
}

}  // namespace clearview::render::reference
