// Reading the shared real data: geometry against written-down truth, metadata, label maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "app/common/InfoReport.h"
#include "app/common/Study.h"
#include "core/Error.h"
#include "io/DicomSeg.h"
#include "io/MeshReader.h"
#include "io/SurfaceExport.h"
#include "io/VolumeReaders.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SmoothedIndicator.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

using test::sharedData;

TEST(DicomGeometry, TotalSegAbdomenJpeg2000) {
    REQUIRE_SHARED_DATA();
    std::string choice;
    const Volume v = io::readDicomSeries(sharedData("ct/totalseg-abdomen-j2k"), "", {}, &choice);
    EXPECT_EQ(v.grid.dims, (std::array<int, 3>{512, 512, 20}));
    EXPECT_NEAR(v.grid.spacing.x, 0.9765625, 1e-6);
    EXPECT_NEAR(v.grid.spacing.y, 0.9765625, 1e-6);
    EXPECT_NEAR(v.grid.spacing.z, 2.0, 1e-6);
    const auto [lo, hi] = std::minmax_element(v.voxels.begin(), v.voxels.end());
    EXPECT_EQ(*lo, -1024);
    EXPECT_EQ(*hi, 1839);
    EXPECT_EQ(v.study.modality, "CT");
    EXPECT_EQ(v.study.slices, 20);
    EXPECT_TRUE(v.warnings.empty());
    // Axial, patient-aligned: identity direction.
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(v.grid.direction.m[r][c], r == c ? 1 : 0, 1e-6);
}

TEST(DicomGeometry, PhilipsPhantomHead) {
    REQUIRE_SHARED_DATA();
    const Volume v = io::readDicomSeries(sharedData("ct/philips-phantom-5mm"), "");
    EXPECT_EQ(v.grid.dims, (std::array<int, 3>{512, 512, 28}));
    EXPECT_NEAR(v.grid.spacing.x, 0.451171875, 1e-6);
    EXPECT_NEAR(v.grid.spacing.z, 5.0, 1e-6);
    EXPECT_NEAR(v.grid.origin.x, -115.5, 1e-3);
    EXPECT_NEAR(v.grid.origin.y, -1.85, 1e-3);
    EXPECT_NEAR(v.grid.origin.z, 696.21, 1e-3);
    EXPECT_EQ(v.study.slices, 28);
    EXPECT_EQ(v.study.seriesDescription, "STD BRAIN 5MM");
    // Slices are sorted along the normal: positions rise with k.
    EXPECT_GT(v.grid.indexToLps({0, 0, 27}).z, v.grid.indexToLps({0, 0, 0}).z);
}

TEST(DicomGeometry, TiltedUnevenSeriesIsFlagged) {
    REQUIRE_SHARED_DATA();
    const Volume v = io::readDicomSeries(sharedData("ct/ge-head-tilt-gaps"), "");
    EXPECT_EQ(v.study.slices, 28);
    const auto has = [&](const char* text) {
        return std::any_of(v.warnings.begin(), v.warnings.end(),
                           [&](const std::string& w) { return w.find(text) != std::string::npos; });
    };
    EXPECT_TRUE(has("uneven slice distances")) << "never silently mis-spaced";
    EXPECT_TRUE(has("tilt of 18.5"));
    EXPECT_TRUE(has("slices farther apart than the usual 4.00 mm between 19.4 and 110.4 mm"));
}

// ONE volume over the whole scanned range, each slice's pixels at the LPS points its tags give.
void expectSlicesInPlace(const std::string& folder, double interpolatedTolerance) {
    const Volume v = io::readDicomSeries(sharedData(folder), "");
    ASSERT_GE(v.study.files.size(), 3u);
    const std::size_t n = v.study.files.size();
    for (std::size_t k : {std::size_t(0), n / 2, n - 1}) {
        const Volume slice = io::readVolumeFile(v.study.files[k]);  // one file: ITK's own geometry
        ASSERT_EQ(slice.grid.dims[2], 1);
        for (const auto& [i, j] : {std::pair{256, 256}, std::pair{200, 300}, std::pair{300, 180}}) {
            const Vec3 lps = slice.grid.indexToLps({double(i), double(j), 0});
            double hu = 0;
            ASSERT_TRUE(sampleTrilinear(v.grid, v.voxels, v.grid.lpsToIndex(lps), hu))
                << folder << " slice " << k << " lies outside the volume";
            // The grid keeps the first slice's pixel lattice: there values are exact; elsewhere
            // a tilt shifts slices by fractions of a pixel and values are interpolated.
            const double tolerance = k == 0 ? 1.0 : interpolatedTolerance;
            EXPECT_NEAR(hu, slice.at(i, j, 0), tolerance)
                << folder << " slice " << k << " pixel " << i << "," << j;
        }
    }
}

TEST(DicomGeometry, TiltedSeriesWithGapsBecomesOneCorrectVolume) {
    REQUIRE_SHARED_DATA();
    const Volume v = io::readDicomSeries(sharedData("ct/ge-head-tilt-gaps"), "");
    // The scanned range, slice positions (S) 5.8 to 157.8 mm, lies inside the one volume.
    double zMin = 1e9, zMax = -1e9;
    for (const Vec3& c : v.grid.cornersLps()) {
        zMin = std::min(zMin, c.z);
        zMax = std::max(zMax, c.z);
    }
    EXPECT_LT(zMin, 5.9);
    EXPECT_GT(zMax, 157.7);
    // An unsheared grid: orthonormal axes, the third along the slice normal (tilted 18.5 degrees).
    EXPECT_NEAR(std::abs(determinant(v.grid.direction)), 1, 1e-9);
    EXPECT_NEAR(std::acos(v.grid.direction.m[2][2]) * 180 / 3.14159265358979, 18.5, 0.1);
    expectSlicesInPlace("ct/ge-head-tilt-gaps", 40);
}

TEST(DicomGeometry, TiltedPhantomKeepsEverySliceInPlace) {
    REQUIRE_SHARED_DATA();
    expectSlicesInPlace("ct/philips-phantom-tilt", 40);
}

// Golden geometry of every set in ../shared/data/ct: what the tags give (pixel spacing, the first
// slice's position, the tilt of the slice normal: cos 18.5 deg = 0.948324) and the notices a user
// reads. Values at points are checked against each file's own geometry in expectSlicesInPlace.
struct Golden {
    const char* folder;
    std::array<int, 3> dims;
    Vec3 spacing, origin;
    double normalY, normalZ;  // the grid's third axis (0, normalY, normalZ)
    int slices;
    std::vector<std::string> warnings;  // each must appear (as a fragment), and no others
};

TEST(DicomGeometry, GoldenGeometryOfEveryCtSet) {
    REQUIRE_SHARED_DATA();
    const std::vector<Golden> sets = {
        {"ct/ge-head-tilt-gaps",
         {512, 611, 135},
         {0.488281, 0.488281, 1.075286},
         {-125.0, -169.3823, 21.1745},
         0.317305,
         0.948324,
         28,
         {"gantry tilt of 18.5 degrees",
          "slices farther apart than the usual 4.00 mm between 19.4 and 110.4 mm",
          "uneven slice distances (1.08 to 7.00 mm)"}},
        {"ct/philips-phantom-5mm",
         {512, 512, 28},
         {0.451172, 0.451172, 5.0},
         {-115.5, -1.85, 696.21},
         0,
         1,
         28,
         {}},
        {"ct/philips-phantom-tilt",
         {512, 600, 54},
         {0.482422, 0.482422, 2.370809},
         {-123.5, -55.9003, 755.8158},
         0.317305,
         0.948324,
         54,
         {"gantry tilt of 18.5 degrees"}},
        {"ct/totalseg-abdomen-j2k",
         {512, 512, 20},
         {0.976562, 0.976562, 2.0},
         {-249.5117, -437.5117, -804.5},
         0,
         1,
         20,
         {}},
    };
    for (const Golden& g : sets) {
        SCOPED_TRACE(g.folder);
        const Volume v = io::readDicomSeries(sharedData(g.folder), "");
        EXPECT_EQ(v.grid.dims, g.dims);
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(v.grid.spacing[a], g.spacing[a], 1e-5) << a;
            EXPECT_NEAR(v.grid.origin[a], g.origin[a], 1e-3) << a;
        }
        // Rows along +x (L), columns and the normal in the y-z plane.
        EXPECT_NEAR(v.grid.direction.m[0][0], 1, 1e-6);
        EXPECT_NEAR(v.grid.direction.m[1][2], g.normalY, 1e-5);
        EXPECT_NEAR(v.grid.direction.m[2][2], g.normalZ, 1e-5);
        EXPECT_NEAR(determinant(v.grid.direction), 1, 1e-9);
        EXPECT_EQ(v.study.slices, g.slices);
        EXPECT_EQ(v.warnings.size(), g.warnings.size());
        for (const std::string& w : g.warnings)
            EXPECT_TRUE(
                std::any_of(v.warnings.begin(), v.warnings.end(),
                            [&](const std::string& x) { return x.find(w) != std::string::npos; }))
                << "missing notice: " << w;
    }
    expectSlicesInPlace("ct/philips-phantom-5mm", 1.0);
    expectSlicesInPlace("ct/totalseg-abdomen-j2k", 1.0);
}

TEST(DicomGeometry, EnhancedMultiFrameCtTakesItsPerFramePositions) {
    REQUIRE_SHARED_DATA();
    // syntax/eCT_Supplemental.dcm: two frames at S = -159 and -149 mm (Plane Position in the
    // per-frame functional groups), rows along -L (Plane Orientation), 0.388672 mm pixels.
    const Volume v = io::readVolumeFile(sharedData("syntax/eCT_Supplemental.dcm"));
    EXPECT_EQ(v.grid.dims, (std::array<int, 3>{512, 512, 2}));
    EXPECT_NEAR(v.grid.origin.x, 99.5, 1e-3);
    EXPECT_NEAR(v.grid.origin.y, -301.5, 1e-3);
    EXPECT_NEAR(v.grid.origin.z, -159.0, 1e-3);
    EXPECT_NEAR(v.grid.spacing.x, 0.388672, 1e-6);
    EXPECT_NEAR(v.grid.spacing.z, 10.0, 1e-6);
    EXPECT_NEAR(v.grid.direction.m[0][0], -1, 1e-9);
    EXPECT_NEAR(v.grid.indexToLps({0, 0, 1}).z, -149.0, 1e-3);
}

TEST(DicomSeries, FolderWithoutDicomIsAnError) {
    REQUIRE_SHARED_DATA();
    try {
        io::readDicomSeries(sharedData("volumes/headsq"), "");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no DICOM"), std::string::npos) << e.what();
    }
}

TEST(DicomSeries, UnknownSeriesSelectorIsAnError) {
    REQUIRE_SHARED_DATA();
    EXPECT_THROW(io::readDicomSeries(sharedData("ct/philips-phantom-5mm"), "7"), InputError);
    EXPECT_NO_THROW(io::readDicomSeries(sharedData("ct/philips-phantom-5mm"), "1"));
}

TEST(VolumeFiles, HeadsqNrrdWithNumberedSlices) {
    REQUIRE_SHARED_DATA();
    const Volume v = io::readVolumeFile(sharedData("volumes/headsq/quarter.nhdr"));
    EXPECT_EQ(v.grid.dims, (std::array<int, 3>{64, 64, 93}));
    EXPECT_NEAR(v.grid.spacing.x, 3.2, 1e-9);
    EXPECT_NEAR(v.grid.spacing.z, 1.5, 1e-9);
    const auto [lo, hi] = std::minmax_element(v.voxels.begin(), v.voxels.end());
    EXPECT_EQ(*lo, 0);
    EXPECT_EQ(*hi, 3926);
}

TEST(VolumeFiles, NiftiAndVtiAndNrrd) {
    REQUIRE_SHARED_DATA();
    const Volume ct = io::readVolumeFile(sharedData("labels/totalseg-abdomen-ct.nii.gz"));
    EXPECT_EQ(ct.grid.dims, (std::array<int, 3>{122, 101, 112}));
    EXPECT_NEAR(ct.grid.spacing.z, 3.0, 1e-4);
    const Volume engine = io::readVolumeFile(sharedData("volumes/engine.vti"));
    EXPECT_EQ(engine.grid.dims, (std::array<int, 3>{256, 256, 128}));
    const Volume tooth = io::readVolumeFile(sharedData("volumes/tooth.nrrd"));
    EXPECT_EQ(tooth.grid.dims, (std::array<int, 3>{103, 94, 161}));
}

TEST(VolumeFiles, ForeignFileIsRefusedWithItsName) {
    try {
        io::readVolumeFile(sharedData("SOURCES.md"));
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("SOURCES.md"), std::string::npos) << e.what();
    }
    EXPECT_THROW(io::readVolumeFile(sharedData("does-not-exist.nii.gz")), InputError);
}

// DICOM Segmentations (seg/dcmqi) against the NRRD label maps they were made from.

// The voxels carrying `value` in any layer of `m`, as linear indices.
std::vector<std::size_t> voxelsOf(const LabelMap& m, int value) {
    std::vector<bool> wanted(65536, false);
    wanted[std::size_t(value)] = true;
    std::vector<std::size_t> out;
    for (std::size_t n = 0; n < m.labels.size(); ++n)
        if (m.carries(n, wanted))
            out.push_back(n);
    return out;
}

TEST(DicomSeg, LiverEqualsTheLabelMapItWasMadeFrom) {
    REQUIRE_SHARED_DATA();
    const LabelMap seg = io::readLabelMap(sharedData("seg/dcmqi/liver.dcm"));
    const LabelMap nrrd = io::readLabelMap(sharedData("seg/dcmqi/liver_seg.nrrd"));
    ASSERT_TRUE(seg.grid.sameAs(nrrd.grid, 1e-3)) << "same grid in LPS";
    ASSERT_EQ(seg.segments.size(), 1u);
    EXPECT_EQ(seg.segments[0].name, "Liver");
    EXPECT_TRUE(seg.moreLayers.empty());
    const auto a = voxelsOf(seg, 1), b = voxelsOf(nrrd, 1);
    EXPECT_GT(a.size(), 100000u);
    EXPECT_EQ(a, b) << "every voxel of the SEG is a voxel of the NRRD and back";
}

TEST(DicomSeg, OverlappingSegmentsStaySeparate) {
    REQUIRE_SHARED_DATA();
    // partial_overlaps.dcm holds 5 segments, some overlapping; partial_overlaps-1..3.nrrd are the
    // label maps they came from. Each segment must equal exactly one label of one of those maps.
    const LabelMap seg = io::readLabelMap(sharedData("seg/dcmqi/partial_overlaps.dcm"));
    ASSERT_EQ(seg.segments.size(), 5u);
    EXPECT_FALSE(seg.moreLayers.empty()) << "overlaps need further layers";
    std::vector<std::vector<std::size_t>> truth;
    for (int f = 1; f <= 3; ++f) {
        const LabelMap m = io::readLabelMap(
            sharedData("seg/dcmqi/partial_overlaps-" + std::to_string(f) + ".nrrd"));
        ASSERT_TRUE(seg.grid.sameAs(m.grid, 1e-3));
        for (const Segment& s : m.segments)
            truth.push_back(voxelsOf(m, s.value));
    }
    std::vector<std::string> names;
    for (const Segment& s : seg.segments) {
        names.push_back(s.name);
        const auto mine = voxelsOf(seg, s.value);
        EXPECT_FALSE(mine.empty()) << s.name;
        EXPECT_EQ(std::count(truth.begin(), truth.end(), mine), 1)
            << s.name << " matches no label of the NRRDs";
    }
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names,
              (std::vector<std::string>{"DARK_BLUE", "GREEN", "LIGHT_BLUE", "ORANGE", "PURPLE"}));
    // Colours from the recommended CIELab values: GREEN is green, ORANGE is orange.
    for (const Segment& s : seg.segments) {
        if (s.name == "GREEN") {
            EXPECT_GT(s.color[1], std::max(s.color[0], s.color[2]));
        }
        if (s.name == "ORANGE") {
            EXPECT_TRUE(s.color[0] > s.color[1] && s.color[1] > s.color[2]);
        }
    }
    // A segment on a single slice still has a surface to show.
    for (const Segment& s : seg.segments)
        EXPECT_NO_THROW(seg::smoothedIndicator(seg, {s.value})) << s.name;
}

TEST(DicomSeg, FramesThatDoNotFillWholeBytes) {
    REQUIRE_SHARED_DATA();
    // 23 x 38 pixels are 874 bits a frame: frames start mid-byte in the packed pixel data.
    for (const std::string size : {"23x38x3", "24x38x3"}) {
        const LabelMap seg = io::readLabelMap(sharedData("seg/dcmqi/" + size + "/seg/label.seg"));
        const LabelMap nrrd =
            io::readLabelMap(sharedData("seg/dcmqi/" + size + "/nrrd/label.nrrd"));
        ASSERT_TRUE(seg.grid.sameAs(nrrd.grid, 1e-3)) << size;
        EXPECT_EQ(voxelsOf(seg, 1), voxelsOf(nrrd, 1)) << size;
    }
}

TEST(DicomSeg, TheReferencedSeriesIsFoundByUid) {
    REQUIRE_SHARED_DATA();
    // Only the SEG is given: its folder holds nine series; the one it references is taken.
    app::StudyRequest r;
    r.labelsFile = sharedData("seg/dcmqi/liver.dcm");
    const app::Study s = app::loadStudy(r);
    EXPECT_EQ(s.volume.study.seriesUid, io::referencedSeriesUid(r.labelsFile));
    EXPECT_EQ(s.volume.study.seriesUid,
              "1.2.392.200103.20080913.113635.1.2009.6.22.21.43.10.23430.1");
    ASSERT_TRUE(s.labels);
    EXPECT_TRUE(s.labels->grid.sameAs(s.volume.grid));
}

TEST(DicomSeg, LabelMapSegmentationIsRefusedByName) {
    REQUIRE_SHARED_DATA();
    try {
        (void)io::readLabelMap(sharedData("seg/dcmqi/sparse-labelmap-noppv.dcm"));
        FAIL() << "not readable by this build";
    } catch (const InputError& e) {
        EXPECT_NE(
            std::string(e.what()).find("sparse-labelmap-noppv.dcm: a DICOM Label Map Segmentation"),
            std::string::npos)
            << e.what();
    }
}

TEST(LabelMaps, SlicerSegNrrdNamesColoursAndValues) {
    // A segmentation as 3D Slicer writes it: one layer, segment fields in key:=value lines.
    const std::string path = test::outputDir() + "/two-organs.seg.nrrd";
    {
        std::ofstream f(path, std::ios::binary);
        f << "NRRD0004\ntype: unsigned char\ndimension: 3\nspace: left-posterior-superior\nsizes: "
             "4 3 2\n"
             "space directions: (2,0,0) (0,2,0) (0,0,3)\nspace origin: (-10,20,30)\nencoding: raw\n"
             "Segment0_ID:=Segment_1\nSegment0_Name:=kidney tumour\nSegment0_Color:=1 0.5 0\n"
             "Segment0_LabelValue:=3\nSegment0_Layer:=0\n"
             "Segment1_ID:=Segment_2\nSegment1_Name:=renal artery\nSegment1_Color:=0.2 0.2 1\n"
             "Segment1_LabelValue:=7\nSegment1_Layer:=0\n\n";
        std::string voxels(24, '\0');
        voxels[0] = 3;
        voxels[1] = 3;
        voxels[23] = 7;
        f << voxels;
    }
    const LabelMap m = io::readLabelMap(path);
    ASSERT_EQ(m.segments.size(), 2u);
    EXPECT_EQ(m.segments[0].value, 3);
    EXPECT_EQ(m.segments[0].name, "kidney tumour");
    EXPECT_EQ(m.segments[0].color, (std::array<uint8_t, 3>{255, 128, 0}));
    EXPECT_EQ(m.segments[1].name, "renal artery");
    EXPECT_EQ(m.segments[1].color, (std::array<uint8_t, 3>{51, 51, 255}));
    EXPECT_NEAR(m.grid.origin.x, -10, 1e-9);
    EXPECT_NEAR(m.grid.spacing.z, 3, 1e-9);
    const auto stats = seg::segmentStats(m);
    EXPECT_EQ(stats[0].voxels, 2u);
    EXPECT_NEAR(stats[0].centroidLps.x, -9, 1e-9);  // voxels i = 0, 1 at x = -10, -8
}

TEST(LabelMaps, SlicerSegNrrdWithOverlappingLayers) {
    // Slicer writes overlapping segments as a 4-D NRRD: a list axis of layers first. Here a tumour
    // (layer 0, value 1) and a vessel (layer 1, value 1: the same value in another layer) share
    // voxel 5, and a cyst (layer 0, value 2) lies apart. Each must stay its own segment.
    const std::string path = test::outputDir() + "/layers.seg.nrrd";
    {
        std::ofstream f(path, std::ios::binary);
        f << "NRRD0004\ntype: unsigned char\ndimension: 4\nspace: left-posterior-superior\nsizes: "
             "2 4 3 2\n"
             "space directions: none (2,0,0) (0,2,0) (0,0,3)\nkinds: list domain domain domain\n"
             "space origin: (-10,20,30)\nencoding: raw\n"
             "Segment0_Name:=tumour\nSegment0_LabelValue:=1\nSegment0_Layer:=0\nSegment0_Color:=1 "
             "0 0\n"
             "Segment1_Name:=vessel\nSegment1_LabelValue:=1\nSegment1_Layer:=1\nSegment1_Color:=0 "
             "0 1\n"
             "Segment2_Name:=cyst\nSegment2_LabelValue:=2\nSegment2_Layer:=0\n\n";
        std::string voxels(48, '\0');  // (layer, i, j, k), layer fastest
        auto at = [&](int layer, int n) -> char& { return voxels[std::size_t(2 * n + layer)]; };
        at(0, 4) = at(0, 5) = 1;  // tumour: voxels 4, 5
        at(1, 5) = at(1, 6) = 1;  // vessel: voxels 5, 6
        at(0, 23) = 2;            // cyst: the last voxel
        f << voxels;
    }
    const LabelMap m = io::readLabelMap(path);
    ASSERT_EQ(m.segments.size(), 3u);
    EXPECT_EQ(m.moreLayers.size(), 1u);
    auto voxelsNamed = [&](const std::string& name) {
        for (const Segment& s : m.segments)
            if (s.name == name)
                return voxelsOf(m, s.value);
        return std::vector<std::size_t>{};
    };
    EXPECT_EQ(voxelsNamed("tumour"), (std::vector<std::size_t>{4, 5}));
    EXPECT_EQ(voxelsNamed("vessel"), (std::vector<std::size_t>{5, 6}));
    EXPECT_EQ(voxelsNamed("cyst"), (std::vector<std::size_t>{23}));
    EXPECT_EQ(m.segments[1].color, (std::array<uint8_t, 3>{0, 0, 255}));
    EXPECT_NEAR(m.grid.spacing.z, 3, 1e-9);
    const auto stats = seg::segmentStats(m);
    EXPECT_EQ(stats[0].voxels + stats[1].voxels + stats[2].voxels, 5u);
    // On another grid the layers are resampled together and stay apart.
    Grid finer = m.grid;
    finer.dims = {8, 6, 4};
    finer.spacing = m.grid.spacing / 2.0;
    const LabelMap r = seg::resampleNearest(m, finer);
    ASSERT_EQ(r.moreLayers.size(), 1u);
    for (const auto& st : seg::segmentStats(r))
        EXPECT_GE(st.voxels, 4u) << st.value;
}

TEST(Meshes, SegmentSurfaceToStlInLps) {
    const app::Study s = app::loadStudy(app::StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(s.labels.has_value());
    int liver = 0;
    for (const Segment& seg : s.labels->segments)
        if (seg.name == "liver")
            liver = seg.value;
    const std::string path = test::outputDir() + "/liver.stl";
    std::filesystem::remove(path);
    const std::size_t triangles =
        io::writeSurfaceStl(path, seg::smoothedIndicator(*s.labels, {liver}), false);
    EXPECT_GT(triangles, 5000u);
    EXPECT_THROW(io::writeSurfaceStl(path, seg::smoothedIndicator(*s.labels, {liver}), false),
                 OutputError);
    const Mesh m = io::readMesh(path);
    EXPECT_EQ(m.triangles.size(), triangles);
    // The centroid of what the closed surface encloses (tetrahedra from the origin to each
    // triangle), against that of the segment's voxels.
    Vec3 moment;
    double volume = 0;
    for (const auto& t : m.triangles) {
        const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
        const double v = dot(a, cross(b, c)) / 6;
        volume += v;
        moment = moment + (a + b + c) * (v / 4);
    }
    const Vec3 mean = moment / volume;
    const auto stats = seg::segmentStats(*s.labels);
    const auto it = std::find_if(stats.begin(), stats.end(),
                                 [&](const seg::SegmentStats& st) { return st.value == liver; });
    ASSERT_NE(it, stats.end());
    EXPECT_LT(length(mean - it->centroidLps), 1.0) << "the surface encloses the segment (LPS mm)";
    int outward = 0;
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
        outward += dot(m.normals[i], m.vertices[i] - it->centroidLps) > 0;
    EXPECT_GT(outward, int(0.7 * m.vertices.size())) << "triangles wound with normals pointing out";
}

TEST(Meshes, FootbonesPly) {
    REQUIRE_SHARED_DATA();
    const Mesh m = io::readMesh(sharedData("meshes/footbones.ply"));
    EXPECT_EQ(m.vertices.size(), 2154u);
    EXPECT_EQ(m.triangles.size(), 4204u);
    ASSERT_EQ(m.normals.size(), m.vertices.size());
    for (const Vec3& n : m.normals)
        ASSERT_NEAR(length(n), 1.0, 1e-6);
    EXPECT_THROW(io::readMesh(sharedData("SOURCES.md")), InputError);
}

TEST(LabelMaps, AbdomenNamesAndCentroids) {
    REQUIRE_SHARED_DATA();
    LabelMap m = io::readLabelMap(sharedData("labels/totalseg-abdomen-seg.nii.gz"));
    io::applyLabelNames(m, sharedData("labels/totalsegmentator-v2-total-names.tsv"));
    const Segment* liver = nullptr;
    for (const Segment& s : m.segments)
        if (s.name == "liver")
            liver = &s;
    ASSERT_NE(liver, nullptr);
    const auto stats = seg::segmentStats(m);
    const auto it = std::find_if(stats.begin(), stats.end(), [&](const seg::SegmentStats& s) {
        return s.value == liver->value;
    });
    ASSERT_NE(it, stats.end());
    EXPECT_GT(it->voxels, 1000u);
    // The liver lies in the patient's right (LPS x < the body's centre).
    const Vec3 c = m.grid.centerLps();
    EXPECT_LT(it->centroidLps.x, c.x);
}

TEST(Study, AbdomenSampleLoadsWithLabelsOnTheCtGrid) {
    const app::Study s = app::loadStudy(app::StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(s.labels.has_value());
    EXPECT_TRUE(s.labels->grid.sameAs(s.volume.grid));
    EXPECT_EQ(s.labels->labels.size(), s.volume.voxels.size());
    const auto report = app::infoReport(s, {s.volume.grid.centerLps(), {1e4, 0, 0}});
    EXPECT_GT(report["labels"].size(), 20u);
    EXPECT_TRUE(report["probes"][0]["value"].is_number());
    EXPECT_TRUE(report["probes"][1]["value"].is_null());
}

TEST(Study, LabelsOnAnotherGridAreResampled) {
    REQUIRE_SHARED_DATA();
    app::StudyRequest r;
    r.volumeFile = sharedData("labels/totalseg-abdomen-ct.nii.gz");
    r.labelsFile = sharedData("labels/totalseg-small-seg.nii.gz");
    const app::Study s = app::loadStudy(r);
    ASSERT_TRUE(s.labels.has_value());
    EXPECT_TRUE(s.labels->grid.sameAs(s.volume.grid));
    EXPECT_TRUE(std::any_of(s.notices.begin(), s.notices.end(), [](const std::string& n) {
        return n.find("resampled") != std::string::npos;
    }));
}

TEST(Study, FlippedNiftiLabelsLandOnTheirOrgans) {
    REQUIRE_SHARED_DATA();
    // The label map stores its rows flipped against the DICOM series; its affine says so. After
    // resampling onto the CT grid every organ's LPS centroid must be where ITK puts it in the
    // NIfTI itself, and the liver must lie in the patient's right.
    app::StudyRequest r;
    r.dicomFolder = sharedData("ct/totalseg-abdomen-j2k");
    r.labelsFile = sharedData("labels/totalseg-abdomen-j2k-seg.nii.gz");
    r.labelNames = sharedData("labels/totalsegmentator-v2-total-names.tsv");
    const app::Study s = app::loadStudy(r);
    ASSERT_TRUE(s.labels && s.labelsAsStored);
    const auto stored = seg::segmentStats(*s.labelsAsStored);
    const auto onCt = seg::segmentStats(*s.labels);
    ASSERT_EQ(stored.size(), onCt.size());
    int compared = 0;
    for (std::size_t i = 0; i < stored.size(); ++i) {
        if (stored[i].voxels < 1000)
            continue;
        EXPECT_LT(length(stored[i].centroidLps - onCt[i].centroidLps), 1.0)
            << s.labels->segments[i].name;
        ++compared;
    }
    EXPECT_GE(compared, 4);
    const Segment* liver = nullptr;
    const Segment* spleen = nullptr;
    for (const Segment& seg : s.labels->segments) {
        if (seg.name == "liver")
            liver = &seg;
        if (seg.name == "spleen")
            spleen = &seg;
    }
    ASSERT_TRUE(liver && spleen);
    auto centroidOf = [&](int value) {
        for (const auto& st : onCt)
            if (st.value == value)
                return st.centroidLps;
        return Vec3{};
    };
    EXPECT_LT(centroidOf(liver->value).x, 0) << "the liver lies in the patient's right (LPS x < 0)";
    EXPECT_GT(centroidOf(spleen->value).x, 0) << "the spleen in the left";
}

TEST(Study, ProbeIsTrilinearHu) {
    const app::Study s = app::loadStudy(app::StudyRequest{});
    const Grid& g = s.volume.grid;
    // At a voxel centre the probe is that voxel's HU exactly.
    const auto v = app::probeLps(s.volume, g.indexToLps({256, 200, 14}));
    ASSERT_TRUE(v.has_value());
    EXPECT_DOUBLE_EQ(*v, s.volume.at(256, 200, 14));
    EXPECT_FALSE(app::probeLps(s.volume, g.indexToLps({-2, 0, 0})).has_value());
}

}  // namespace
}  // namespace clearview
