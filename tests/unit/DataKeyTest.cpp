// render::DataKey: the typed key of a layer's data, its order and its text.
#include <gtest/gtest.h>

#include <map>

#include "app/common/Presets.h"
#include "core/Error.h"
#include "render/DataKey.h"
#include "render/ViewSettings.h"

namespace clearview {
namespace {

using render::DataKey;

TEST(DataKey, EachLayerSourceGivesItsKind) {
    render::Layer l;
    EXPECT_EQ(l.key(), DataKey::ct()) << "an iso layer samples the CT";
    l.source = render::LayerSource::Volume;
    EXPECT_EQ(l.key(), DataKey::ct());
    l.source = render::LayerSource::Segment;
    l.segments = {3, 5};
    l.name = "liver";  // the name is what the user typed; the key is the label values
    EXPECT_EQ(l.key(), DataKey::segment({3, 5}));
    l.source = render::LayerSource::Mesh;
    l.meshPath = "/data/a+b.ply";
    EXPECT_EQ(l.key(), DataKey::mesh("/data/a+b.ply"));
    EXPECT_NE(l.key(), DataKey::meshField("/data/a+b.ply"));
}

TEST(DataKey, KeysOfDifferentDataDifferAndOrder) {
    const std::vector<DataKey> keys = {
        DataKey::ct(),         DataKey::segment({3}),      DataKey::segment({3, 5}),
        DataKey::segment({5}), DataKey::mesh("segment:3"), DataKey::meshField("segment:3"),
        DataKey::mesh("")};
    std::map<DataKey, int> byKey;
    for (std::size_t i = 0; i < keys.size(); ++i)
        byKey[keys[i]] = int(i);
    EXPECT_EQ(byKey.size(), keys.size()) << "no two keys collide";
    for (std::size_t i = 0; i < keys.size(); ++i)
        EXPECT_EQ(byKey.at(keys[i]), int(i));
    EXPECT_LT(DataKey::segment({3}), DataKey::segment({3, 5}));
}

TEST(DataKey, TextNamesTheDataInMessages) {
    EXPECT_EQ(DataKey::ct().text(), "");
    EXPECT_EQ(DataKey::segment({3, 5}).text(), "segment:3+5");
    EXPECT_EQ(DataKey::mesh("/x.ply").text(), "mesh:/x.ply");
    EXPECT_EQ(DataKey::meshField("/x.ply").text(), "meshfield:/x.ply");
}

TEST(DataKey, SpecOfAnUnnamedSegmentLayerListsItsValues) {
    render::Layer l;
    l.source = render::LayerSource::Segment;
    l.segments = {3, 5};
    EXPECT_EQ(app::layerSpec(l), "segment:3+5");
    l.name = "liver";
    EXPECT_EQ(app::layerSpec(l), "segment:liver");
}

}  // namespace
}  // namespace clearview
