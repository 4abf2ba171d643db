// Default segment colours (app/common/SegmentColors.h), the segments' names, colours and opacities
// in a session (input.segments), and what the CLI makes of them (loadStudy, resolveSegmentLayers).
#include <gtest/gtest.h>

#include <cmath>

#include <set>

#include "app/common/LayerData.h"
#include "app/common/SegmentColors.h"
#include "app/common/Session.h"
#include "app/common/Study.h"
#include "core/Error.h"
#include "io/VolumeReaders.h"
#include "support/ImageCompare.h"

namespace clearview::app {
namespace {

using Rgb = std::array<uint8_t, 3>;

TEST(SegmentColorsTest, TheTableNamesStructuresAsSlicersTerminologyColoursThem) {
    EXPECT_EQ(anatomicalColor("liver"), (Rgb{221, 130, 101}));
    EXPECT_EQ(anatomicalColor("spleen"), (Rgb{157, 108, 162}));
    EXPECT_EQ(anatomicalColor("Kidney left"), anatomicalColor("kidney_left"));
    EXPECT_EQ(anatomicalColor("left kidney"), anatomicalColor("kidney_left"));
    EXPECT_EQ(anatomicalColor("Left-Kidney"), (Rgb{212, 126, 151}));
    EXPECT_EQ(anatomicalColor("AORTA"), (Rgb{224, 97, 76}));
    EXPECT_NE(anatomicalColor("vertebrae_L1"), anatomicalColor("vertebrae_L2"));
    EXPECT_FALSE(anatomicalColor("label 7"));
    EXPECT_FALSE(anatomicalColor(""));
}

TEST(SegmentColorsTest, NamedSegmentsTakeTheTablesColoursOthersDifferFromTheirNeighbours) {
    REQUIRE_SHARED_DATA();
    LabelMap named = io::readLabelMap(test::sharedData("labels/totalseg-abdomen-seg.nii.gz"));
    io::applyLabelNames(named, test::sharedData("labels/totalsegmentator-v2-total-names.tsv"));
    applyDefaultColors(named);
    // The table's colour, kept apart from the skin's: the liver (221 130 101, 19 from the skin)
    // deepens, what already stands apart keeps its colour.
    std::size_t fromTable = 0, deepened = 0;
    for (const Segment& s : named.segments)
        if (const auto c = anatomicalColor(s.name)) {
            EXPECT_EQ(s.color, apartFromSkin(*c)) << s.name;
            EXPECT_GE(colorDifference(s.color, kSkinReference), kMinSkinContrast - 1) << s.name;
            ++fromTable;
            deepened += s.color != *c;
            if (colorDifference(*c, kSkinReference) >= kMinSkinContrast) {
                EXPECT_EQ(s.color, *c) << s.name;
            }
        }
    EXPECT_GT(fromTable, named.segments.size() * 9 / 10);
    EXPECT_GT(deepened, 0u);
    const Segment* liver = nullptr;
    for (const Segment& s : named.segments)
        liver = s.name == "liver" ? &s : liver;
    ASSERT_TRUE(liver);
    const auto lab = rgbToLab(liver->color), table = rgbToLab({221, 130, 101});
    EXPECT_LT(lab[0], table[0]) << "darker";
    EXPECT_NEAR(std::atan2(lab[2], lab[1]), std::atan2(table[2], table[1]), 0.15) << "same hue";

    // Without names: no two segments that touch, nor two in label order, share a colour.
    LabelMap bare = io::readLabelMap(test::sharedData("labels/totalseg-abdomen-seg.nii.gz"));
    applyDefaultColors(bare);
    const auto touching = touchingSegments(bare);
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < bare.segments.size(); ++i) {
        for (std::size_t j : touching[i]) {
            EXPECT_NE(bare.segments[i].color, bare.segments[j].color)
                << bare.segments[i].value << " touches " << bare.segments[j].value;
            ++pairs;
        }
        if (i > 0) {
            EXPECT_NE(bare.segments[i].color, bare.segments[i - 1].color);
        }
    }
    EXPECT_GT(pairs, 100u) << "the organs of an abdomen touch";
    std::set<Rgb> distinct;
    for (const Segment& s : bare.segments)
        distinct.insert(s.color);
    EXPECT_GE(distinct.size(), 24u) << "not one colour for all";

    // A colour the file gave stays.
    LabelMap given = bare;
    given.segments[0].color = {1, 2, 3};
    given.segments[0].colorGiven = true;
    applyDefaultColors(given);
    EXPECT_EQ(given.segments[0].color, (Rgb{1, 2, 3}));
}

TEST(SegmentColorsTest, ASessionKeepsTheSegmentsAndTheCliDrawsWithThem) {
    Session s;
    s.study.sample = "abdomen";
    Segment liver;
    liver.value = 5;
    liver.name = "Leber";
    liver.color = {0, 0, 255};
    liver.colorGiven = true;
    liver.opacity = 0.25f;
    s.study.segments = {liver};
    s.view.layers.back().opacity = 0.5f;
    const Session back = sessionFromJson(nlohmann::json::parse(sessionToJson(s).dump()), "test");
    ASSERT_EQ(back.study.segments.size(), 1u);
    EXPECT_EQ(back.study.segments[0], liver);
    EXPECT_EQ(back.view.layers.back().opacity, 0.5f);
    EXPECT_EQ(sessionToJson(s)["input"]["segments"][0]["color"], "#0000ff");

    auto refused = [](const std::string& segments) {
        try {
            sessionFromJson(
                nlohmann::json::parse(R"({"version": 4, "input": {"segments": )" + segments + "}}"),
                "s.json");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(refused(R"([{"label": 5, "opacity": 2}])").find("input.segments[].opacity"),
              std::string::npos);
    EXPECT_NE(refused(R"([{"label": 0}])").find("no label value"), std::string::npos);
    EXPECT_NE(refused(R"([{"label": 3, "colour": "#ff0000"}])").find("unknown key"),
              std::string::npos);
    EXPECT_NE(refused(R"([{"label": 3, "color": "red"}])").find("#rrggbb"), std::string::npos);

    // The CLI's path: the study loads with the session's names and colours, and a segment layer
    // named by the new name takes its colour.
    const Study study = loadStudy(back.study);
    ASSERT_TRUE(study.labels);
    EXPECT_EQ(study.labels->find(5)->name, "Leber");
    EXPECT_EQ(study.labels->find(5)->color, (Rgb{0, 0, 255}));
    EXPECT_EQ(study.labelsAsStored->find(5)->name, "Leber");
    EXPECT_EQ(study.labels->find(1)->color, *anatomicalColor("spleen"));
    render::ViewSettings view;
    render::Layer l;
    l.source = render::LayerSource::Segment;
    l.role = render::LayerRole::Focus;
    l.name = "leber";
    view.layers = {l};
    resolveSegmentLayers(view, study);
    EXPECT_EQ(view.layers[0].segments, std::vector<int>{5});
    EXPECT_EQ(view.layers[0].color, (std::array<float, 3>{0, 0, 1}));
}

}  // namespace
}  // namespace clearview::app
