// The renderer takes what layers need as values the application gives it (docs/ARCHITECTURE.md): a
// volume layer's transfer function, fields and meshes under typed keys. It reads no file itself,
// and a changed table re-renders while the same one does not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "GlTestEnvironment.h"
#include "Phantom.h"
#include "app/common/TransferFunctions.h"
#include "core/Error.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "support/ImageCompare.h"
#include "support/Messages.h"

namespace clearview::test {
namespace {

constexpr int kW = 96, kH = 72;

class LayerValuesTest : public ::testing::Test {
  protected:
    void SetUp() override {
        REQUIRE_GL();
        phantom = makeBallPhantom();
        renderer = std::make_unique<render::Renderer>();
        renderer->setVolume(phantom.volume);
        renderer->setViewport(kW, kH);
        target = std::make_unique<render::OffscreenTarget>(kW, kH);
    }

    // A volume context over the phantom's inner sphere, through the transfer function `tf`.
    render::ViewSettings volumeOver(const std::string& tf) const {
        render::ViewSettings s = render::skinBonePreset();
        s.layers[0].source = render::LayerSource::Volume;
        s.layers[0].transferFunction = tf;
        s.layers[1].isoHu = 350;
        s.emptySpaceSkipping = false;
        return s;
    }

    render::RgbaImage draw(const render::ViewSettings& s) {
        renderer->setSettings(s);
        renderer->render(target->framebuffer());
        return target->read();
    }

    BallPhantom phantom;
    std::unique_ptr<render::Renderer> renderer;
    std::unique_ptr<render::OffscreenTarget> target;
};

TEST_F(LayerValuesTest, AVolumeLayerNeedsItsTransferFunctionGiven) {
    const render::ViewSettings s = volumeOver("ct-bone");
    EXPECT_THROW(renderer->setSettings(s), UsageError);
    EXPECT_NE(messageOf([&] { renderer->setSettings(s); }).find("\"ct-bone\""), std::string::npos)
        << messageOf([&] { renderer->setSettings(s); });
    EXPECT_FALSE(renderer->hasTransferFunction("ct-bone"));
    renderer->setTransferFunction("ct-bone", app::transferPreset("ct-bone"));
    EXPECT_TRUE(renderer->hasTransferFunction("ct-bone"));
    EXPECT_NO_THROW(renderer->setSettings(s));
}

TEST_F(LayerValuesTest, AChangedTableReRendersTheSameOneDoesNot) {
    render::TransferFunction tf = app::transferPreset("ct-soft-tissue");
    renderer->setTransferFunction("mine", tf);
    const render::ViewSettings s = volumeOver("mine");
    const render::RgbaImage first = draw(s);
    const render::PassCounts before = renderer->passCounts();

    renderer->setTransferFunction("mine", tf);  // the same table again: nothing to redo
    const render::RgbaImage same = draw(s);
    EXPECT_EQ(renderer->passCounts().extraction, before.extraction);
    EXPECT_EQ(compareImages(first, same, 0).maxChannelDiff, 0);

    for (render::TransferPoint& p : tf.points)
        p.rgb = {0.1f, 0.9f, 0.2f};  // green, same opacity
    renderer->setTransferFunction("mine", tf);
    const render::RgbaImage green = draw(s);
    EXPECT_EQ(renderer->passCounts().extraction, before.extraction + 1);
    EXPECT_GT(compareImages(first, green, 2).fractionOverTolerance, 0.01)
        << "the new colours must show";
}

TEST_F(LayerValuesTest, SettingsChangesReadNoFile) {
    // A transfer function of one's own, read by the application; the file then goes away. The
    // renderer has the table: hotspot moves and layer changes still render.
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "cv-layer-values";
    std::filesystem::create_directories(dir);
    const std::filesystem::path file = dir / "own.json";
    std::ofstream(file)
        << R"({"name": "own", "points": [{"hu": -200, "rgb": [1, 0.5, 0.2], "opacity": 0},
                                                       {"hu": 200, "rgb": [1, 0.5, 0.2], "opacity": 0.05}]})";
    renderer->setTransferFunction(file.string(), app::transferFunctionNamed(file.string()));
    std::filesystem::remove_all(dir);

    render::ViewSettings s = volumeOver(file.string());
    draw(s);
    const render::PassCounts before = renderer->passCounts();
    s.hasFocusPoint = true;
    for (double dx : {-4.0, 0.0, 4.0}) {
        s.focusPoint = phantom.centre + Vec3{dx, 0, 0};
        EXPECT_NO_THROW(draw(s));
    }
    EXPECT_EQ(renderer->passCounts().extraction, before.extraction) << "a hotspot move only blends";
    s.layers[1].isoHu = 300;
    EXPECT_NO_THROW(draw(s));
    EXPECT_EQ(renderer->passCounts().extraction, before.extraction + 1);
}

TEST_F(LayerValuesTest, FieldsAndMeshesAreKeptUnderTypedKeys) {
    Volume field = phantom.volume;
    renderer->setField(render::DataKey::segment({3, 5}), field);
    EXPECT_TRUE(renderer->hasField(render::DataKey::segment({3, 5})));
    EXPECT_FALSE(renderer->hasField(render::DataKey::segment({3})));
    EXPECT_FALSE(renderer->hasField(render::DataKey::meshField("3+5")));
    EXPECT_FALSE(renderer->hasMesh(render::DataKey::mesh("/a.ply")));
    Mesh triangle;
    triangle.vertices = {phantom.centre, phantom.centre + Vec3{5, 0, 0},
                         phantom.centre + Vec3{0, 0, 5}};
    triangle.normals.assign(3, Vec3{0, -1, 0});
    triangle.triangles = {{0, 1, 2}};
    renderer->setMesh(render::DataKey::mesh("/a.ply"), triangle);
    EXPECT_TRUE(renderer->hasMesh(render::DataKey::mesh("/a.ply")));
    EXPECT_FALSE(renderer->hasMesh(render::DataKey::meshField("/a.ply")));
}

}  // namespace
}  // namespace clearview::test
