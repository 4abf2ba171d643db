// Whole frames from the GL passes against the CPU reference renderer (tests/reference) on tiny
// analytic scenes: every layer type, importance measure and shader. On failure both images and
// their difference are written to the build's test output.
#include <gtest/gtest.h>

#include <optional>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "GlTestEnvironment.h"
#include "Phantom.h"
#include "app/common/TransferFunctions.h"
#include "core/MeshTopology.h"
#include "reference/ReferenceRenderer.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/passes/LayerPlan.h"
#include "segmentation/MeshIndicator.h"
#include "segmentation/SmoothedIndicator.h"
#include "support/Fixtures.h"
#include "support/ImageCompare.h"

namespace clearview::test {
namespace {

constexpr int kW = 72, kH = 56;

// A closed sphere mesh (UV sphere, one vertex at each pole) in LPS mm with outward normals.
Mesh sphereMesh(Vec3 centre, double radius, int rings = 12, int segments = 18) {
    Mesh m;
    auto vertex = [&](double th, double ph) {
        const Vec3 n{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
        m.vertices.push_back(centre + radius * n);
        m.normals.push_back(n);
    };
    const double pi = 3.14159265358979;
    vertex(0, 0);  // 0: the pole at +z, then rings 1 .. rings-1, then the pole at -z
    for (int r = 1; r < rings; ++r)
        for (int s = 0; s < segments; ++s)
            vertex(pi * r / rings, 2 * pi * s / segments);
    vertex(pi, 0);
    const uint32_t south = uint32_t(m.vertices.size() - 1);
    auto at = [&](int r, int s) { return uint32_t(1 + (r - 1) * segments + (s % segments)); };
    for (int s = 0; s < segments; ++s) {
        m.triangles.push_back({0, at(1, s), at(1, s + 1)});
        m.triangles.push_back({south, at(rings - 1, s + 1), at(rings - 1, s)});
    }
    for (int r = 1; r + 1 < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            m.triangles.push_back({at(r, s), at(r + 1, s), at(r, s + 1)});
            m.triangles.push_back({at(r, s + 1), at(r + 1, s), at(r + 1, s + 1)});
        }
    return m;
}

// A label map on the phantom's grid: label 2 inside a ball of 6 mm off the centre.
LabelMap ballLabels(const BallPhantom& p, Vec3 centre, double radius) {
    LabelMap m;
    m.grid = p.volume.grid;
    m.labels.assign(m.grid.voxelCount(), 0);
    for (int k = 0; k < m.grid.dims[2]; ++k)
        for (int j = 0; j < m.grid.dims[1]; ++j)
            for (int i = 0; i < m.grid.dims[0]; ++i)
                if (length(m.grid.indexToLps({double(i), double(j), double(k)}) - centre) <= radius)
                    m.labels[m.grid.linearIndex(i, j, k)] = 2;
    m.segments = {{2, "ball", {40, 200, 90}}};
    m.sourcePath = "test ball";
    return m;
}

// The fixture's ball segment (label 2) as a focus layer.
render::Layer segmentFocus(render::SurfaceShader shader = render::SurfaceShader::Diffuse) {
    render::Layer seg;
    seg.role = render::LayerRole::Focus;
    seg.source = render::LayerSource::Segment;
    seg.segments = {2};
    seg.shader = shader;
    return seg;
}

class ReferenceTest : public ::testing::Test {
  protected:
    void SetUp() override {
        REQUIRE_GL();
        phantom = makeBallPhantom();
        labels = ballLabels(phantom, phantom.centre + Vec3{0, -2, 3}, 6);
        indicator = seg::smoothedIndicator(labels, {2});
        mesh = sphereMesh(phantom.centre + Vec3{3, 0, -2}, 5);
        renderer = std::make_unique<render::Renderer>();
        renderer->setVolume(phantom.volume);
        renderer->setField(render::DataKey::segment({2}), indicator);
        renderer->setMesh(render::DataKey::mesh("sphere"), mesh);
        for (const std::string tf : {"ct-soft-tissue", "ct-bone"}) {
            transfers[tf] = app::transferPreset(tf);
            renderer->setTransferFunction(tf, transfers[tf]);
        }
        renderer->setViewport(kW, kH);
        target = std::make_unique<render::OffscreenTarget>(kW, kH);
    }

    render::ViewSettings base() const {
        render::ViewSettings s = test::skinAndBone();
        s.layers[1].isoHu = 350;
        s.emptySpaceSkipping = false;  // the reference marches every step
        s.camera.azimuthDeg = 25;
        s.camera.elevationDeg = 10;
        s.camera.zoom = 1.8;
        s.hasFocusPoint = true;
        s.focusPoint = phantom.centre - Vec3{0, phantom.outerRadius, 0};
        s.radiusMm = 11;
        return s;
    }

    // GL against reference: at most `allowed` of the pixels may differ by more than 2/255.
    void expectMatch(const render::ViewSettings& s, const std::string& name,
                     double allowed = 0.01) {
        renderer->setSettings(s);
        renderer->render(target->framebuffer());
        const render::RgbaImage gl = target->read();
        render::reference::Scene scene;
        scene.ct = &phantom.volume;
        scene.fields[render::DataKey::segment({2})] = &indicator;
        scene.meshes[render::DataKey::mesh("sphere")] = &mesh;
        scene.transfers = transfers;
        const render::RgbaImage cpu = render::reference::renderFrame(scene, s, kW, kH);
        const ImageDiff d = compareImages(gl, cpu, 2);
        int distinct = 0;  // the scene must show something, not an empty frame on both sides
        for (std::size_t i = 0; i + 4 < cpu.pixels.size(); i += 4)
            distinct += cpu.pixels[i] != cpu.pixels[i + 4];
        EXPECT_GT(distinct, 50) << name << ": the reference frame is nearly uniform";
        const char* keep = std::getenv("CLEARVIEW_WRITE_COMPARISONS");  // to look at them
        if (keep && std::string(keep) == "1")
            writeComparison(name, gl, cpu);
        std::printf("%s: %.3f%% of pixels beyond 2/255, max difference %d\n", name.c_str(),
                    d.fractionOverTolerance * 100, d.maxChannelDiff);
        if (d.fractionOverTolerance > allowed) {
            writeComparison(name, gl, cpu);
            ADD_FAILURE() << name << ": " << d.fractionOverTolerance * 100
                          << "% of pixels differ by more than 2/255 (max " << d.maxChannelDiff
                          << "); images in " << outputDir();
        }
    }

    BallPhantom phantom;
    LabelMap labels;
    Volume indicator;
    Mesh mesh;
    std::map<std::string, render::TransferFunction> transfers;  // by name, as the app reads them
    std::unique_ptr<render::Renderer> renderer;
    std::unique_ptr<render::OffscreenTarget> target;
};

TEST_F(ReferenceTest, SkinAndBoneWithCurvatureImportance) {
    expectMatch(base(), "ref-skin-bone-curvature");
}

TEST_F(ReferenceTest, DistanceImportance) {
    render::ViewSettings s = base();
    s.importance = render::ImportanceMode::Distance;
    s.distanceScaleMm = 12;
    expectMatch(s, "ref-distance");
}

// Where the march along -N meets no focus within its reach (here a reach shorter than the gap
// from the skin to the bone), distance importance reads the focus seen along the view (6.4).
TEST_F(ReferenceTest, DistanceImportanceWithoutAFocusAlongTheNormalReadsTheView) {
    render::ViewSettings s = base();
    s.importance = render::ImportanceMode::Distance;
    s.distanceScaleMm = 40;
    s.maxProximityMm = 1;
    s.border = 0;  // no ring: only the clearing tells the frames apart
    expectMatch(s, "ref-distance-along-the-view");
    // The march finds nothing there, and the bone lies behind the skin along the view.
    renderer->setSettings(s);
    const render::PixelProbe centre = renderer->probe(kW / 2, kH / 2);
    EXPECT_FALSE(centre.normalDistanceMm);
    ASSERT_TRUE(centre.viewDistanceMm) << "the bone lies behind the skin at the centre";
    EXPECT_GT(*centre.viewDistanceMm, 1.0);
    // So the hotspot clears over the bone: pixels differ from the same view without a hotspot
    // (with I = 1 where the march found nothing, the two frames were the same).
    renderer->render(target->framebuffer());
    const render::RgbaImage with = target->read();
    render::ViewSettings without = s;
    without.hasFocusPoint = false;
    renderer->setSettings(without);
    renderer->render(target->framebuffer());
    const render::RgbaImage shut = target->read();
    int cleared = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c)
                if (std::abs(int(with.at(x, y)[c]) - int(shut.at(x, y)[c])) > 20) {
                    ++cleared;
                    break;
                }
    EXPECT_GT(cleared, 30) << "the hotspot clears the skin over the bone seen along the view, "
                           << *centre.viewDistanceMm << " mm behind the skin at the centre";
}

TEST_F(ReferenceTest, ViewDistanceImportance) {
    render::ViewSettings s = base();
    s.importance = render::ImportanceMode::ViewDistance;
    s.distanceScaleMm = 9;
    expectMatch(s, "ref-view-distance");
}

TEST_F(ReferenceTest, DiffuseAndGoochShaders) {
    render::ViewSettings s = base();
    s.layers[0].shader = render::SurfaceShader::Gooch;
    s.layers[0].color = {0.3f, 0.6f, 0.9f};
    s.layers[1].shader = render::SurfaceShader::Diffuse;
    s.layers[1].color = {0.9f, 0.8f, 0.3f};
    s.ambient = 0.3;
    s.lightOffsetMm = {40, 0, 30};
    expectMatch(s, "ref-diffuse-gooch");
}

TEST_F(ReferenceTest, SegmentFocusLayer) {
    render::ViewSettings s = base();
    render::Layer seg = segmentFocus();
    seg.color = {0.2f, 0.8f, 0.4f};
    s.layers = {s.layers[0], seg};
    s.radiusMm = 14;
    expectMatch(s, "ref-segment");
}

TEST_F(ReferenceTest, VolumeContextLayer) {
    render::ViewSettings s = base();
    render::Layer vol;
    vol.source = render::LayerSource::Volume;
    vol.transferFunction = "ct-soft-tissue";
    s.layers = {vol, s.layers[1]};
    s.contextWeight = 0.5;
    expectMatch(s, "ref-volume");
}

TEST_F(ReferenceTest, MeshFocusInsideRayCastContext) {
    render::ViewSettings s = base();
    render::Layer m;
    m.role = render::LayerRole::Focus;
    m.source = render::LayerSource::Mesh;
    m.meshPath = "sphere";
    m.shader = render::SurfaceShader::Gooch;
    m.color = {0.8f, 0.3f, 0.3f};
    s.layers = {s.layers[0], m};
    s.radiusMm = 14;
    // Rasterised and ray-traced triangles differ along their edges: allow those pixels.
    expectMatch(s, "ref-mesh", 0.03);
}

TEST_F(ReferenceTest, ThreeChainedContextsAndTwoFocusLayers) {
    render::ViewSettings s = base();
    render::Layer outer = s.layers[0], middle = s.layers[0], inner = s.layers[1];
    middle.isoHu = -200;
    middle.shader = render::SurfaceShader::Gooch;
    middle.color = {0.5f, 0.5f, 0.9f};
    const render::Layer seg = segmentFocus();
    inner.role = render::LayerRole::Focus;
    render::Layer third = middle;
    third.isoHu = 100;
    s.layers = {outer, middle, third, seg, inner};
    expectMatch(s, "ref-chain");
}

// Layer opacity: two focus surfaces, one inside the other, the outer half opaque (the inner
// shows through it), under a context at 0.6 of its hotspot alpha.
TEST_F(ReferenceTest, HalfOpaqueFocusSurfacesOverOneAnother) {
    render::ViewSettings s = base();
    render::Layer skin = s.layers[0], outer = s.layers[1], inner = segmentFocus();
    skin.opacity = 0.6f;
    outer.isoHu = 100;
    outer.shader = render::SurfaceShader::Gooch;
    outer.color = {0.2f, 0.4f, 0.9f};
    outer.opacity = 0.5f;
    s.layers = {skin, outer, inner};
    s.radiusMm = 16;
    expectMatch(s, "ref-opacity");
    // And the opacity matters: the same scene opaque is another image.
    renderer->setSettings(s);
    renderer->render(target->framebuffer());
    const render::RgbaImage half = target->read();
    s.layers[1].opacity = 1;
    renderer->setSettings(s);
    renderer->render(target->framebuffer());
    EXPECT_GT(compareImages(half, target->read(), 2).fractionOverTolerance, 0.01);
}

TEST_F(ReferenceTest, TwelveLayersInOnePass) {
    // More layers than a fragment shader has render targets: ten chained contexts (every 100 HU
    // from -900 to 0), a segment and the bone as focus.
    render::ViewSettings s = base();
    std::vector<render::Layer> layers;
    for (int k = 0; k < 10; ++k) {
        render::Layer l;
        l.isoHu = -900 + 100 * k;
        l.shader = k % 2 ? render::SurfaceShader::Gooch : render::SurfaceShader::Skin;
        l.color = {0.2f + 0.08f * k, 0.5f, 0.9f - 0.08f * k};
        layers.push_back(l);
    }
    render::Layer seg = segmentFocus();
    layers.push_back(seg);
    layers.push_back(s.layers[1]);
    s.layers = layers;
    s.contextWeight = 0.4;
    s.radiusMm = 16;
    expectMatch(s, "ref-twelve-layers");
    // Each context layer's hit lies outside the next one's along the ray (the chain).
    renderer->setSettings(s);
    const render::PixelProbe p = renderer->probe(kW / 2, kH / 2);
    for (int k = 1; k < 10; ++k) {
        ASSERT_TRUE(p.layers[std::size_t(k)].hit) << k;
        EXPECT_GE(p.layers[std::size_t(k)].t, p.layers[std::size_t(k - 1)].t) << k;
    }
}

TEST(SegmentSurface, SmoothedIndicatorGivesSmoothNormals) {
    REQUIRE_GL();
    // A voxelised sphere label: its raw boundary is all stairs; the 0.5 surface of the smoothed
    // indicator must follow the sphere, with normals within 10 degrees of the radial direction.
    BallPhantom p = makeBallPhantom();
    const Vec3 c = p.centre;
    const LabelMap labels = ballLabels(p, c, 11);
    const Volume ind = seg::smoothedIndicator(labels, {2});
    render::Renderer r;
    r.setVolume(p.volume);
    r.setField(render::DataKey::segment({2}), ind);
    r.setViewport(120, 100);
    render::ViewSettings s;
    s.layers = {segmentFocus(render::SurfaceShader::Skin)};
    s.camera.zoom = 2;
    s.camera.azimuthDeg = 17;
    r.setSettings(s);
    double worst = 0;
    int checked = 0;
    for (int y = 2; y < 100; y += 3)
        for (int x = 2; x < 120; x += 3) {
            const render::PixelProbe pr = r.probe(x, y);
            if (!pr.layers[0].hit)
                continue;
            const Vec3 radial = normalize(pr.layers[0].lps - c);
            // Grazing silhouettes aside (where a pixel straddles the rim), every normal is radial.
            if (dot(radial, -r.camera().rayDirection(x + 0.5, y + 0.5, 120, 100)) < 0.3)
                continue;
            worst = std::max(worst, std::acos(std::min(1.0, dot(pr.layers[0].normal, radial))) *
                                        180 / 3.14159265);
            EXPECT_NEAR(length(pr.layers[0].lps - c), 11, 1.2);
            ++checked;
        }
    EXPECT_GT(checked, 100);
    EXPECT_LT(worst, 10.0) << "stairs would give about 45 degrees";
}

TEST_F(ReferenceTest, VolumeFocusUnderASkin) {
    // The paper's last figure: a surface context over the inside rendered directly.
    render::ViewSettings s = base();
    render::Layer vol;
    vol.role = render::LayerRole::Focus;
    vol.source = render::LayerSource::Volume;
    vol.transferFunction = "ct-bone";
    s.layers = {s.layers[0], vol};
    s.radiusMm = 13;
    expectMatch(s, "ref-volume-focus");
    renderer->setSettings(s);
    const render::PixelProbe p = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(p.layers[1].hit) << "the volume focus shows under the hotspot";
    EXPECT_GE(p.layers[1].t, p.layers[0].t) << "behind the context surface";
    // The hotspot clears the skin over it: the centre differs from the skin without a hotspot.
    render::ViewSettings closed = s;
    closed.hasFocusPoint = false;
    renderer->setSettings(closed);
    renderer->render(target->framebuffer());
    const render::RgbaImage opaque = target->read();
    renderer->setSettings(s);
    renderer->render(target->framebuffer());
    const render::RgbaImage open = target->read();
    EXPECT_GT(compareImages(open, opaque, 8).fractionOverTolerance, 0.02);
}

TEST_F(ReferenceTest, ThickSlicesShadedFromTheBSpline) {
    // The phantom resampled to 3 mm slices: its iso-surfaces' normals come from the CT's smooth
    // reconstruction (the B-spline of its prefiltered copy), in both renderers; without it the
    // slices show as terraces. The smoothed frames agree on all but 0.5 % of the pixels: a
    // reference that left the prefilter out differed on 1.3 %.
    Volume thick = phantom.volume;
    thick.grid.dims[2] = 14;
    thick.grid.spacing.z = 3.0;
    thick.voxels.assign(thick.grid.voxelCount(), 0);
    for (int k = 0; k < 14; ++k)
        for (int j = 0; j < thick.grid.dims[1]; ++j)
            for (int i = 0; i < thick.grid.dims[0]; ++i) {
                const Vec3 p = thick.grid.indexToLps({double(i), double(j), double(k)});
                const Vec3 src = phantom.volume.grid.lpsToIndex(p);
                const int kk =
                    std::clamp(int(std::lround(src.z)), 0, phantom.volume.grid.dims[2] - 1);
                thick.voxels[thick.grid.linearIndex(i, j, k)] = phantom.volume.at(i, j, kk);
            }
    ASSERT_TRUE(thick.grid.hasThickSlices());
    renderer->setVolume(thick);
    render::ViewSettings s = base();
    s.layers = {s.layers[0], s.layers[1]};
    render::reference::Scene scene;
    scene.ct = &thick;
    std::vector<render::RgbaImage> frames;
    for (const bool smooth : {true, false}) {
        s.smoothThickSlices = smooth;
        renderer->setSettings(s);
        renderer->render(target->framebuffer());
        const render::RgbaImage gl = target->read();
        frames.push_back(gl);
        const ImageDiff d = compareImages(gl, render::reference::renderFrame(scene, s, kW, kH), 2);
        std::printf("thick slices, smoothing %s: %.3f%% of pixels beyond 2/255\n",
                    smooth ? "on" : "off", d.fractionOverTolerance * 100);
        EXPECT_LT(d.fractionOverTolerance, smooth ? 0.005 : 0.02)
            << (smooth ? "smoothed" : "as sampled");
    }
    EXPECT_GT(compareImages(frames[0], frames[1], 2).fractionOverTolerance, 0.01)
        << "the smoothing must show";
}

TEST_F(ReferenceTest, AMeshFocusIsATargetOfDistanceImportance) {
    // The mesh sphere (5 mm about a point 3 mm left, 2 mm inferior of the centre) as the focus,
    // measured through its field: from the skin's anterior pole straight back, the ray meets it
    // sqrt(25 - 13) = 3.46 mm before the centre's depth, so 15 - 3.46 = 11.54 mm in.
    const Volume field = seg::meshIndicator(mesh, 1.0);
    render::Layer m;
    m.role = render::LayerRole::Focus;
    m.source = render::LayerSource::Mesh;
    m.meshPath = "sphere";
    m.shader = render::SurfaceShader::Gooch;
    render::ViewSettings s = base();
    s.camera = {};
    s.layers = {s.layers[0], m};
    s.importance = render::ImportanceMode::Distance;
    s.distanceScaleMm = 12;
    renderer->setSettings(s);
    EXPECT_FALSE(renderer->probe(kW / 2, kH / 2).normalDistanceMm)
        << "without its field a mesh is no target";
    renderer->setField(render::meshFieldKey(m), field);
    renderer->setSettings(s);
    const render::PixelProbe p = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(p.normalDistanceMm);
    EXPECT_NEAR(*p.normalDistanceMm, 15 - std::sqrt(12.0), 0.8)
        << "the UV sphere's facets and a voxel";
    renderer->render(target->framebuffer());
    const render::RgbaImage gl = target->read();
    render::reference::Scene scene;
    scene.ct = &phantom.volume;
    scene.meshes[render::DataKey::mesh("sphere")] = &mesh;
    scene.fields[render::meshFieldKey(m)] = &field;
    const ImageDiff d = compareImages(gl, render::reference::renderFrame(scene, s, kW, kH), 2);
    EXPECT_LT(d.fractionOverTolerance, 0.03)
        << "against the reference (rasterised mesh edges aside)";
}

TEST_F(ReferenceTest, AnOpenMeshFocusIsMeasuredToItsSurface) {
    // An open mesh has no inside. Its field is a shell about the surface: the sphere of 10 mm with
    // a band of triangles missing keeps no voxel of its field beyond 1.5 mm of the sphere (an
    // inside found by counting crossings would streak out of the hole to the field's edge).
    const Vec3 c = phantom.centre;
    Mesh open = sphereMesh(c, 10);
    open.triangles.erase(open.triangles.begin() + 80, open.triangles.begin() + 110);
    ASSERT_FALSE(isClosed(open));
    const Volume shell = seg::meshIndicator(open, 1.0);
    int onSurface = 0;
    for (int k = 0; k < shell.grid.dims[2]; ++k)
        for (int j = 0; j < shell.grid.dims[1]; ++j)
            for (int i = 0; i < shell.grid.dims[0]; ++i) {
                if (shell.at(i, j, k) < kVoxelMax / 2)
                    continue;
                const Vec3 p = shell.grid.indexToLps({double(i), double(j), double(k)});
                ASSERT_NEAR(length(p - c), 10, 1.0) << "a shell voxel far from the surface";
                ++onSurface;
            }
    EXPECT_GT(onSurface, 1000) << "the shell covers the sphere";

    // A flat patch 10 mm behind the skin's anterior pole, as the focus: the distance figure from
    // the skin straight back is 10 mm, within the field's voxel.
    Mesh patch;
    const double y = c.y - 5;
    patch.vertices = {
        {c.x - 8, y, c.z - 8}, {c.x + 8, y, c.z - 8}, {c.x + 8, y, c.z + 8}, {c.x - 8, y, c.z + 8}};
    patch.normals.assign(4, Vec3{0, -1, 0});
    patch.triangles = {{0, 1, 2}, {0, 2, 3}};
    renderer->setMesh(render::DataKey::mesh("patch"), patch);
    render::Layer m;
    m.role = render::LayerRole::Focus;
    m.source = render::LayerSource::Mesh;
    m.meshPath = "patch";
    render::ViewSettings s = base();
    s.camera = {};
    s.layers = {s.layers[0], m};
    s.importance = render::ImportanceMode::Distance;
    s.distanceScaleMm = 12;
    renderer->setField(render::meshFieldKey(m), seg::meshIndicator(patch, 1.0));
    renderer->setSettings(s);
    const render::PixelProbe p = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(p.layers[0].hit);
    ASSERT_LT(p.layers[0].lps.y, y - 5) << "the skin lies in front of the patch";
    ASSERT_TRUE(p.normalDistanceMm);
    EXPECT_NEAR(*p.normalDistanceMm, y - p.layers[0].lps.y, 0.75)
        << "half a voxel before the patch";
}

TEST_F(ReferenceTest, CropBoxAndClipPlaneMakeCutFaces) {
    // The anterior third of the phantom cropped away, and an oblique plane through it: the rays
    // meet the cut first. Distance importance, so the cut's proximity rule shows in the frame.
    render::ViewSettings s = base();
    s.importance = render::ImportanceMode::Distance;
    s.distanceScaleMm = 12;
    const Vec3 c = phantom.centre;
    s.cropLps = render::CropBox{c - Vec3{40, 5, 40}, c + Vec3{40, 40, 40}};
    s.clipPlanes = {{c + Vec3{6, 0, 0}, normalize(Vec3{-1, 0.2, 0.1})}};
    s.focusPoint = c - Vec3{0, 5, 0};
    expectMatch(s, "ref-cut");
    renderer->setSettings(s);
    // The centre ray enters the kept part through the crop face, which lies in the soft tissue.
    const render::PixelProbe centre = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(centre.layers[0].hit);
    EXPECT_TRUE(centre.layers[0].onCut);
    EXPECT_NEAR(centre.layers[0].lps.y, c.y - 5, 0.05) << "the hit lies on the crop face";
    EXPECT_FALSE(centre.normalDistanceMm) << "a cut face is no surface of the patient";
    EXPECT_FALSE(centre.viewDistanceMm);
    // Without the cuts the same pixel meets the skin itself, with a proximity figure.
    render::ViewSettings uncut = s;
    uncut.cropLps.reset();
    uncut.clipPlanes.clear();
    renderer->setSettings(uncut);
    const render::PixelProbe skin = renderer->probe(kW / 2, kH / 2);
    EXPECT_FALSE(skin.layers[0].onCut);
    EXPECT_TRUE(skin.normalDistanceMm);
}

TEST_F(ReferenceTest, TheVolumesOwnEdgeIsACutFace) {
    // The phantom with its top slices gone: the ball sticks out of the scan's top face, which a
    // superior view sees first.
    Volume cut = phantom.volume;
    cut.grid.dims[2] = 28;
    cut.voxels.resize(cut.grid.voxelCount());
    renderer->setVolume(cut);
    render::ViewSettings s = base();
    s.camera = {};
    s.camera.view = render::ViewDirection::Superior;
    s.hasFocusPoint = false;
    s.importance = render::ImportanceMode::Distance;
    renderer->setSettings(s);
    const render::PixelProbe p = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(p.layers[0].hit && p.layers[1].hit);
    EXPECT_TRUE(p.layers[0].onCut && p.layers[1].onCut)
        << "skin and bone both end at the scan's top face";
    EXPECT_NEAR(p.layers[0].lps.z, cut.grid.indexToLps({0, 0, 27}).z, 0.05);
    EXPECT_FALSE(p.normalDistanceMm);
    render::reference::Scene scene;
    scene.ct = &cut;
    const render::RgbaImage cpu = render::reference::renderFrame(scene, s, kW, kH);
    renderer->render(target->framebuffer());
    const ImageDiff d = compareImages(target->read(), cpu, 2);
    EXPECT_LT(d.fractionOverTolerance, 0.01) << "cut faces against the reference";
}

TEST_F(ReferenceTest, NoDataIsLeftOutAndBothItsSidesAreCutFaces) {
    // Eight planes through the ball's middle hold no data (a stretch of a series without slices):
    // nothing may be drawn there, and what the rays meet beyond it is a cut, not skin or bone.
    Volume gapped = phantom.volume;
    const Grid& g = gapped.grid;
    const std::size_t plane = std::size_t(g.dims[0]) * std::size_t(g.dims[1]);
    std::fill(gapped.voxels.begin() + std::ptrdiff_t(20 * plane),
              gapped.voxels.begin() + std::ptrdiff_t(28 * plane), int16_t(-1024));
    SliceGap gap;
    gap.fromMm = g.indexToLps({0, 0, 19}).z;
    gap.toMm = g.indexToLps({0, 0, 28}).z;
    gap.firstPlane = 20;
    gap.lastPlane = 27;
    gapped.gaps = {gap};
    renderer->setVolume(gapped);
    render::reference::Scene scene;
    scene.ct = &gapped;
    auto matches = [&](const render::ViewSettings& s, const char* name) {
        renderer->setSettings(s);
        renderer->render(target->framebuffer());
        const render::RgbaImage gl = target->read();
        const render::RgbaImage cpu = render::reference::renderFrame(scene, s, kW, kH);
        const ImageDiff d = compareImages(gl, cpu, 2);
        if (d.fractionOverTolerance > 0.01)
            writeComparison(name, gl, cpu);
        EXPECT_LT(d.fractionOverTolerance, 0.01) << name << " against the reference";
    };
    // From the side, level: the centre ray runs inside the stretch and meets nothing.
    render::ViewSettings side = base();
    side.camera = {};
    side.camera.view = render::ViewDirection::Left;
    side.camera.zoom = 1.8;
    side.hasFocusPoint = false;
    renderer->setSettings(side);
    const render::PixelProbe level = renderer->probe(kW / 2, kH / 2);
    EXPECT_FALSE(level.layers[0].hit || level.layers[1].hit) << "no anatomy where no data is";
    matches(side, "ref-no-data-side");
    // From above at 10 degrees, distance importance: the centre ray crosses the stretch inside
    // the ball and meets the lower part's top, a cut face with no proximity figure.
    render::ViewSettings above = base();
    above.importance = render::ImportanceMode::Distance;
    above.distanceScaleMm = 12;
    renderer->setSettings(above);
    const render::PixelProbe p = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(p.layers[0].hit);
    EXPECT_TRUE(p.layers[0].onCut) << "the far side of no data is a cut face";
    EXPECT_NEAR(p.layers[0].lps.z, gap.fromMm, 0.05);
    EXPECT_FALSE(p.normalDistanceMm);
    matches(above, "ref-no-data-above");
    // Without the stretch the same pixel meets the ball's skin itself.
    renderer->setVolume(phantom.volume);
    renderer->setSettings(above);
    const render::PixelProbe whole = renderer->probe(kW / 2, kH / 2);
    EXPECT_FALSE(whole.layers[0].onCut);
}

TEST_F(ReferenceTest, DistanceImportanceOverEveryFocusInAnyOrder) {
    // Two focus surfaces, the segment ball and the bone: the distance is to the nearer, whichever
    // comes first in the list.
    render::ViewSettings s = base();
    s.importance = render::ImportanceMode::Distance;
    s.distanceScaleMm = 12;
    s.layers = {s.layers[0], segmentFocus(), s.layers[1]};
    expectMatch(s, "ref-two-foci");
    renderer->setSettings(s);
    renderer->render(target->framebuffer());
    const render::RgbaImage first = target->read();
    std::swap(s.layers[1], s.layers[2]);
    renderer->setSettings(s);
    renderer->render(target->framebuffer());
    const ImageDiff d = compareImages(first, target->read(), 1);
    EXPECT_LT(d.fractionOverTolerance, 0.001) << "the order of the focus layers must not matter";
    // Per pixel the distance is the smaller of the two foci's own.
    auto distances = [&](const std::vector<render::Layer>& layers) {
        render::ViewSettings one = s;
        one.layers = layers;
        renderer->setSettings(one);
        std::vector<std::optional<double>> out;
        for (int y = 0; y < kH; y += 3)
            for (int x = 0; x < kW; x += 3)
                out.push_back(renderer->probe(x, y).normalDistanceMm);
        return out;
    };
    const auto both = distances(s.layers), boneOnly = distances({s.layers[0], s.layers[1]}),
               segOnly = distances({s.layers[0], s.layers[2]});
    int segmentNearer = 0;
    for (std::size_t i = 0; i < both.size(); ++i) {
        if (!boneOnly[i] && !segOnly[i]) {
            EXPECT_FALSE(both[i]);
            continue;
        }
        const double expected = std::min(boneOnly[i].value_or(1e9), segOnly[i].value_or(1e9));
        ASSERT_TRUE(both[i]) << "sample " << i;
        EXPECT_NEAR(*both[i], expected, 1e-3) << "sample " << i;
        segmentNearer += segOnly[i] && (!boneOnly[i] || *segOnly[i] < *boneOnly[i] - 0.1);
    }
    EXPECT_GT(segmentNearer, 5) << "somewhere the second focus must be the nearer one";
}

// Without a hotspot every layer is opaque: per pixel the nearest hit of the two layers must show,
// whatever their kinds and whichever is the context.
TEST_F(ReferenceTest, EveryKindOccludesByDepth) {
    const Mesh small = sphereMesh(phantom.centre + Vec3{3, 0, -2}, 5),
               large = sphereMesh(phantom.centre, 12);
    renderer->setMesh(render::DataKey::mesh("small"), small);
    renderer->setMesh(render::DataKey::mesh("large"), large);
    auto meshLayer = [](const char* key) {
        render::Layer m;
        m.source = render::LayerSource::Mesh;
        m.meshPath = key;
        m.shader = render::SurfaceShader::Gooch;
        m.color = {0.8f, 0.3f, 0.3f};
        return m;
    };
    render::Layer skin = base().layers[0], bone = base().layers[1], seg = segmentFocus();
    skin.role = bone.role = seg.role = render::LayerRole::Context;
    struct Pair {
        render::Layer context, focus;
        const char* what;
    };
    auto asFocus = [](render::Layer l) {
        l.role = render::LayerRole::Focus;
        return l;
    };
    const std::vector<Pair> pairs = {
        {meshLayer("small"), asFocus(bone), "mesh context behind a ray-cast focus"},
        {meshLayer("large"), asFocus(bone), "mesh context in front of a ray-cast focus"},
        {skin, asFocus(meshLayer("small")), "ray-cast context in front of a mesh focus"},
        {bone, asFocus(meshLayer("large")), "ray-cast context behind a mesh focus"},
        {seg, asFocus(meshLayer("large")), "segment context behind a mesh focus"},
        {meshLayer("large"), asFocus(seg), "mesh context in front of a segment focus"},
        {meshLayer("small"), asFocus(meshLayer("large")), "mesh context behind a mesh focus"},
    };
    auto frame = [&](const std::vector<render::Layer>& layers) {
        render::ViewSettings s = base();
        s.hasFocusPoint = false;
        s.layers = layers;
        renderer->setSettings(s);
        renderer->render(target->framebuffer());
        return target->read();
    };
    for (const Pair& pr : pairs) {
        const render::RgbaImage both = frame({pr.context, pr.focus});
        std::vector<render::PixelProbe> probes;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                probes.push_back(renderer->probe(x, y));
        const render::RgbaImage contextAlone = frame({pr.context}), focusAlone = frame({pr.focus});
        int front = 0, behind = 0;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const render::PixelProbe& p = probes[std::size_t(y * kW + x)];
                if (!p.layers[0].hit || !p.layers[1].hit ||
                    std::abs(p.layers[0].t - p.layers[1].t) < 0.5)
                    continue;
                const bool contextNearer = p.layers[0].t < p.layers[1].t;
                const uint8_t* expected =
                    contextNearer ? contextAlone.at(x, y) : focusAlone.at(x, y);
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(both.at(x, y)[c], expected[c], 1)
                        << pr.what << ": pixel " << x << "," << y << " shows the farther layer";
                ++(contextNearer ? front : behind);
            }
        EXPECT_GT(front + behind, 100) << pr.what << ": the layers overlap on the screen";
    }
}

TEST_F(ReferenceTest, AClosedMeshOpenedByACutShowsItsCap) {
    // A closed sphere mesh cut through its centre by a plane facing the eye: the rays that meet
    // its inside come in through the cut, and see the cap there, a cut face in the CT's grey
    // values. An open mesh (the same sphere, a band of triangles missing) has no inside to cap.
    const Mesh closed = sphereMesh(phantom.centre, 12);
    ASSERT_TRUE(isClosed(closed));
    EXPECT_EQ(outwardNormalSign(closed), 1);
    Mesh inward = closed;
    for (Vec3& n : inward.normals)
        n = -n;
    EXPECT_EQ(outwardNormalSign(inward), -1) << "normals pointing in are turned out";
    Mesh open = closed;
    open.triangles.erase(open.triangles.begin() + 40, open.triangles.begin() + 60);
    EXPECT_FALSE(isClosed(open));
    EXPECT_EQ(outwardNormalSign(open), 0);
    renderer->setMesh(render::DataKey::mesh("closed"), closed);
    renderer->setMesh(render::DataKey::mesh("open"), open);

    render::ViewSettings s = base();
    s.hasFocusPoint = false;
    render::Layer m;
    m.source = render::LayerSource::Mesh;
    m.meshPath = "closed";
    m.shader = render::SurfaceShader::Gooch;
    m.color = {0.8f, 0.3f, 0.3f};
    s.layers = {m};
    const render::CameraFrame cam = render::makeCamera(s.camera, phantom.volume.grid, kW, kH);
    s.clipPlanes = {{phantom.centre, cam.forward}};  // keeps the far half
    renderer->setSettings(s);
    const render::PixelProbe centre = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(centre.layers[0].hit);
    EXPECT_TRUE(centre.layers[0].onCut) << "the inside of the mesh is seen through its cap";
    EXPECT_NEAR(dot(centre.layers[0].lps - phantom.centre, cam.forward), 0, 0.05)
        << "the cap lies on the plane";
    EXPECT_LT(length(centre.layers[0].lps - phantom.centre), 3);

    // GL and the reference agree (the fixture's mesh, which the reference is given, made the
    // closed one).
    mesh = closed;
    renderer->setMesh(render::DataKey::mesh("sphere"), mesh);
    s.layers[0].meshPath = "sphere";
    expectMatch(s, "ref-mesh-cap");

    s.layers[0].meshPath = "open";
    renderer->setSettings(s);
    const render::PixelProbe through = renderer->probe(kW / 2, kH / 2);
    ASSERT_TRUE(through.layers[0].hit);
    EXPECT_FALSE(through.layers[0].onCut) << "an open mesh shows its inside as it is";
}

}  // namespace
}  // namespace clearview::test
