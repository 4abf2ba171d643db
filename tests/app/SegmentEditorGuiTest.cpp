// The Segment Editor dock under Xvfb (docs/SEGMENT-EDITOR.md), driven as a user drives it: its
// buttons and boxes, and real mouse events in the slice views.
//  - A real adult chest (../shared/data/volumes/lidc-chest-8bit.mha) written at test time as a
//    DICOM CT series (HU = 8 x byte - 1000): threshold 200..3000 HU then "keep the largest island"
//    in the dock holds exactly the voxels the CLI's --segment-add makes with the same rules; Edit >
//    Undo and Redo step through them; the Segments dock counts them; shown as the focus with
//    distance importance; exported as DICOM-SEG it reads back with the same voxels; a session
//    keeps it beside itself and opens it again.
//  - The abdomen sample: a paint stroke dragged in the axial view, a scissors shape cutting part
//    of it, each undone; its aorta made with the dock's tools (a click keeping the island) as the
//    CLI makes it; a sphere brushed on the 3D view's skin, cut by scissors over the 3D view, then
//    margin, hollow, fill holes and logical add.
//  - The abdomen's liver: a tumour-like blob (a sphere brush) erased, smoothed (median), an
//    island under 1 mL removed, shown as the focus, cut by scissors (erase outside, fill inside),
//    shrunk by a margin; the masking inside the liver and within a value range; logical subtract
//    and intersect. Each step the core's voxels for the same rule, each undone.
//  - The chest's bone sent by STOW-RS to a DICOMweb archive the test starts (Orthanc on
//    loopback): it lands in the chest's study as a SEG series.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QMouseEvent>
#include <QPushButton>
#include <QSignalSpy>
#include <QToolButton>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "GuiTestMain.h"
#include "ShownWindow.h"
#include "app/common/LayerData.h"
#include "app/common/MadeSegments.h"
#include "app/gui/ArchiveDialog.h"
#include "app/gui/ArchiveNodes.h"
#include "app/gui/ArchiveTransfers.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/MainWindow.h"
#include "app/gui/NodeEditor.h"
#include "app/gui/SegmentEditor.h"
#include "app/gui/SegmentEditorPreview.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/Viewport.h"
#include "io/VolumeReaders.h"
#include "support/ImageCompare.h"
#include "support/Orthanc.h"
#include "support/Paths.h"
#include "support/RunCli.h"
#include "support/SeriesWriter.h"

namespace clearview::app {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Tool = SegmentEditor::Tool;

fs::path outDir(const std::string& name) {
    fs::path d = test::freshOutputPath("segment-editor", name);
    fs::create_directories(d);
    return d;
}

// The chest as a DICOM series: byte b -> 8 b - 1000 HU.
fs::path chestSeries() {
    static const Volume chest = io::readVolumeFile(test::sharedData("volumes/lidc-chest-8bit.mha"));
    test::SeriesOptions o;
    o.slope = 8;
    o.intercept = -1000;
    return test::writeCtSeriesOnce(
        chest, fs::path(test::outputDir()) / "segment-editor" / "chest-series", o);
}

// Label name -> voxels, as the CLI's --info counts them.
std::map<std::string, std::size_t> cliVoxels(std::vector<std::string> args) {
    args.emplace_back("--info");
    const test::CliResult r = test::runCli(args);
    EXPECT_EQ(r.status, 0) << r.err;
    std::map<std::string, std::size_t> out;
    if (r.status != 0)
        return out;
    for (const json& l : json::parse(r.out).value("labels", json::array()))
        out[l["name"].get<std::string>()] = l["voxels"].get<std::size_t>();
    return out;
}

void mouse(QWidget* w, QEvent::Type type, QPointF at, Qt::MouseButton button,
           Qt::MouseButtons held) {
    QMouseEvent e(type, at, w->mapToGlobal(at), button, held, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

// A left drag through these points, with the moves in between as a mouse sends them.
void drag(QWidget* w, const std::vector<QPointF>& points) {
    mouse(w, QEvent::MouseButtonPress, points.front(), Qt::LeftButton, Qt::LeftButton);
    for (std::size_t i = 1; i < points.size(); ++i)
        for (int s = 1; s <= 8; ++s)
            mouse(w, QEvent::MouseMove, points[i - 1] + (points[i] - points[i - 1]) * (s / 8.0),
                  Qt::NoButton, Qt::LeftButton);
    mouse(w, QEvent::MouseButtonRelease, points.back(), Qt::LeftButton, Qt::NoButton);
    QTest::qWait(20);
}

// Where a slice view shows this point (mouse coordinates).
QPointF pixelAt(const SliceView* view, Vec3 lps) {
    const auto p = view->plane().pixelOf(lps);
    return QPointF(p[0] + 0.5, p[1] + 0.5);
}

// The scissors shape these corners make in a slice view, as the core takes it: the straight
// drags between them add only points on its sides.
seg::ScissorsShape sliceShape(const SliceView* view, const std::vector<QPointF>& corners) {
    seg::ScissorsShape shape;
    for (const QPointF& p : corners)
        shape.polygonLps.push_back(view->lpsAtMouse(p));
    shape.direction = view->plane().normal;
    return shape;
}

// A voxel centre at least `mm` inside `m`: of those, the one nearest their centroid (LPS mm).
Vec3 deepInside(const seg::BitMask& m, double mm) {
    const seg::BitMask inner = seg::margin(m, -mm);
    EXPECT_TRUE(inner.any()) << "nothing lies " << mm << " mm inside";
    const Vec3 c = seg::maskStats(inner).centroidLps;
    const Grid& g = m.grid();
    Vec3 best = c;
    double nearest = 1e300;
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (inner.get(i, j, k)) {
                    const Vec3 p = g.indexToLps({double(i), double(j), double(k)});
                    if (length(p - c) < nearest) {
                        nearest = length(p - c);
                        best = p;
                    }
                }
    return best;
}

// The median of the volume's values over a mask.
int medianValue(const Volume& volume, const seg::BitMask& m) {
    std::vector<int16_t> values;
    const auto& d = m.dims();
    for (int k = 0; k < d[2]; ++k)
        for (int j = 0; j < d[1]; ++j)
            for (int i = 0; i < d[0]; ++i)
                if (m.get(i, j, k))
                    values.push_back(volume.at(i, j, k));
    if (values.empty())
        return 0;
    std::nth_element(values.begin(), values.begin() + long(values.size() / 2), values.end());
    return values[values.size() / 2];
}

class SegmentEditorGuiTest : public ::testing::Test {
  protected:
    void SetUp() override {
        QCoreApplication::setAttribute(Qt::AA_DontUseNativeDialogs);
        showMainWindow(window, QSize(1400, 950));
        if (IsSkipped() || HasFatalFailure())
            return;
        v = window->viewport();
        editor = window->segmentEditor();
        ASSERT_NE(editor, nullptr);
        list = window->layersPanel()->segmentList();
        // Its tab chosen, as a user does.
        window->findChild<QWidget*>("segmentEditorDock")->raise();
    }

    void open(const StudyRequest& request) {
        QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
        window->openStudy(request);
        ASSERT_TRUE(
            QTest::qWaitFor([&] { return loaded.count() > 0 && v->hasRenderedVolume(); }, kWaitMs))
            << window->lastError().toStdString();
        // The distance scale measured on the first frame lands a turn later, as a view change of
        // its own: before the first edit, as a user's first click comes later than that.
        QTest::qWait(300);
    }

    void openAbdomen() {
        StudyRequest abdomen;
        abdomen.sample = "abdomen";
        open(abdomen);
    }

    void newSegment(const QString& name) {
        editor->nameEdit->clear();
        QTest::keyClicks(editor->nameEdit, name);
        QTest::mouseClick(editor->newButton, Qt::LeftButton);
        ASSERT_TRUE(editor->hasSegment()) << editor->message().toStdString();
    }

    void chooseTool(Tool t) {
        QTest::mouseClick(editor->toolButtons.at(t), Qt::LeftButton);
        ASSERT_EQ(editor->tool(), t);
    }

    void apply() {
        ASSERT_TRUE(editor->applyButton->isEnabled());
        QTest::mouseClick(editor->applyButton, Qt::LeftButton);
    }

    std::size_t voxels() const { return editor->mask().count(); }

    // The Segments dock's voxel count of this label (0: no row).
    std::size_t listVoxels(int value) const {
        for (int r = 0; r < list->model()->rowCount(); ++r)
            if (list->model()->index(r, SegmentTableModel::Label).data().toInt() == value)
                return list->model()
                    ->index(r, SegmentTableModel::Voxels)
                    .data(SegmentTableModel::kSortRole)
                    .toULongLong();
        return 0;
    }

    void undo() { window->findChild<QAction*>("undoAction")->trigger(); }
    void redo() { window->findChild<QAction*>("redoAction")->trigger(); }

    void shot(const std::string& name) {
        if (const char* dir = std::getenv("CV_SEGMENT_SHOTS")) {
            QTest::qWait(200);
            window->grab().save(QString(dir) + "/" + QString::fromStdString(name) + ".png");
        }
    }

    std::unique_ptr<MainWindow> window;
    Viewport* v = nullptr;
    SegmentEditor* editor = nullptr;
    SegmentList* list = nullptr;
};

TEST_F(SegmentEditorGuiTest, ThresholdAndIslandsAsTheCliUndoExportAndSession) {
    const fs::path series = chestSeries();
    StudyRequest chest;
    chest.dicomFolder = series.string();
    open(chest);
    newSegment("bone");

    chooseTool(Tool::Threshold);
    editor->thresholdLoBox->setValue(200);
    editor->thresholdHiBox->setValue(3000);  // the chest's values end below: the box stops there
    EXPECT_EQ(editor->thresholdLo->value(), 200) << "the slider follows the box";
    ASSERT_NE(editor->shownMask(), &editor->mask()) << "the threshold is previewed";
    const std::size_t previewed = editor->shownMask()->count();
    EXPECT_GT(previewed, 10000u);
    EXPECT_LT(editor->lastPreviewMs(), 1000.0);
    // ... and in 3D, as a surface beyond the layers (made on a worker thread).
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return editor->surfacePreview()->made() > 0 && !editor->surfacePreview()->busy(); },
        kWaitMs));
    EXPECT_TRUE(v->showsPreviewSurface());
    shot("editor-chest-threshold-preview");
    apply();
    const std::size_t thresholded = voxels();
    EXPECT_EQ(thresholded, previewed) << "Apply makes what the preview showed";
    const int value = editor->segmentValue();
    ASSERT_GT(value, 0) << editor->message().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return listVoxels(value) == thresholded; }, kWaitMs))
        << "the Segments dock counts the new segment";

    chooseTool(Tool::Islands);
    editor->islandMode->setCurrentIndex(int(SegmentEditor::IslandMode::Largest));
    apply();
    const std::size_t largest = voxels();
    EXPECT_LT(largest, thresholded);
    EXPECT_EQ(listVoxels(value), largest);

    // The CLI with the same rules: the same voxels.
    const auto cli = cliVoxels(
        {"--dicom", series.string(), "--segment-add", "bone:threshold=200..3000:islands=largest"});
    EXPECT_EQ(cli.at("bone"), largest);

    // Edit > Undo takes the islands step back, Redo puts it again.
    undo();
    EXPECT_EQ(voxels(), thresholded);
    EXPECT_EQ(listVoxels(value), thresholded);
    EXPECT_LT(editor->lastUndoMs(), 2000.0);
    std::cout << "chest bone: threshold " << thresholded << " voxels, largest island " << largest
              << "; preview " << editor->lastPreviewMs() << " ms, undo " << editor->lastUndoMs()
              << " ms\n";
    redo();
    EXPECT_EQ(voxels(), largest);
    EXPECT_EQ(listVoxels(value), largest);

    // Shown as the focus with distance importance, at once.
    QTest::mouseClick(editor->showFocusButton, Qt::LeftButton);
    const render::ViewSettings s = v->settings();
    EXPECT_EQ(s.importance, render::ImportanceMode::Distance);
    EXPECT_TRUE(std::any_of(s.layers.begin(), s.layers.end(), [&](const render::Layer& l) {
        return l.role == render::LayerRole::Focus && l.source == render::LayerSource::Segment &&
               l.segments == std::vector<int>{value} && l.visible;
    }));
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isPreparingSegments() && v->hasRenderedVolume(); },
                                kWaitMs));
    shot("editor-chest-bone");

    // DICOM-SEG: read back through our reader with the same voxels.
    const fs::path d = outDir("chest");
    const std::string seg = (d / "bone-seg.dcm").string();
    ASSERT_TRUE(window->exportSegmentation(QString::fromStdString(seg)))
        << window->lastError().toStdString();
    EXPECT_EQ(cliVoxels({"--dicom", series.string(), "--labels", seg})["bone"], largest);

    // A session keeps it beside itself (never in the series' folder) and opens it again.
    const std::string session = (d / "bone-session.json").string();
    ASSERT_TRUE(window->saveSession(QString::fromStdString(session)));
    const std::string kept = madeSegmentsFileFor(session);
    EXPECT_TRUE(fs::is_regular_file(kept)) << kept;
    EXPECT_EQ(fs::path(kept).parent_path(), d);
    for (const auto& e : fs::directory_iterator(series))
        EXPECT_EQ(e.path().extension(), ".dcm") << "nothing written into the input";
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openSession(QString::fromStdString(session));
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return loaded.count() > 0 && v->hasRenderedVolume(); }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_EQ(studySegmentMask(*window->study(), "bone").count(), largest);
    const int reopened = findSegment(*window->study()->labels, "bone");
    EXPECT_EQ(listVoxels(reopened), largest);
    ASSERT_GT(editor->segmentBox->findData(reopened), -1) << "editable again";
}

TEST_F(SegmentEditorGuiTest, PaintStrokeAndScissorsWithTheMouseEachUndone) {
    openAbdomen();
    newSegment("blob");
    chooseTool(Tool::Paint);
    editor->brushRadius->setValue(10);
    SliceView* axial = window->sliceDock()->view(SliceOrientation::Axial);
    ASSERT_TRUE(axial->isVisible());
    const QPointF mid(axial->width() / 2.0, axial->height() / 2.0);
    const double mmPerPx = axial->plane().mmPerPixel;
    const double along = 60 / mmPerPx;  // a 60 mm stroke across
    drag(axial, {mid - QPointF(along / 2, 0), mid + QPointF(along / 2, 0)});
    const int value = editor->segmentValue();
    ASSERT_GT(value, 0) << editor->message().toStdString();
    const std::size_t painted = voxels();
    // A disc of 10 mm swept 60 mm on one slice: 2 x 10 x 60 + pi 10^2 mm^2.
    const Grid g = window->study()->volume.grid;  // the study is replaced by each edit
    const double expected = (2 * 10 * 60 + M_PI * 100) / (g.spacing.x * g.spacing.y);
    std::cout << "paint stroke: " << painted << " voxels, " << expected << " expected\n";
    EXPECT_NEAR(double(painted), expected, 0.15 * expected);
    EXPECT_EQ(listVoxels(value), painted);
    shot("editor-paint");

    // Scissors: a box over the stroke's right half, erased along the view.
    chooseTool(Tool::Scissors);
    editor->scissorsMode->setCurrentIndex(int(SegmentEditor::ScissorsMode::EraseInside));
    const double h = 20 / mmPerPx;
    drag(axial, {mid + QPointF(0, -h), mid + QPointF(along, -h), mid + QPointF(along, h),
                 mid + QPointF(0, h)});
    const std::size_t cut = voxels();
    EXPECT_LT(cut, painted * 7 / 10) << editor->message().toStdString();
    EXPECT_GT(cut, painted * 3 / 10);
    EXPECT_EQ(listVoxels(value), cut);

    undo();
    EXPECT_EQ(voxels(), painted);
    undo();  // the stroke that made it
    EXPECT_EQ(voxels(), 0u);
    EXPECT_EQ(listVoxels(value), 0u);
    redo();
    EXPECT_EQ(voxels(), painted);
    EXPECT_EQ(listVoxels(value), painted);
}

// The abdomen's aorta as the CLI's test makes it (tests/app/MadeSegmentsCliTest.cpp: blood at 15 to
// 100 HU outside the organs and vessels beside it, a 3 mm opening, the part connected to a seed at
// the aorta's centre on slice 90, a 3 mm closing), made here with the dock: Threshold with the
// masking "outside these segments", Smooth (opening), Islands "keep the one clicked" with a click
// in the axial view, the masking off, Smooth (closing). The same voxels as the CLI, and Dice >= 0.8
// against TotalSegmentator's aorta. Grow's seeds are clicked too: one in the aorta previews a
// region, one in the air is refused with a message.
TEST_F(SegmentEditorGuiTest, AortaMadeInTheDockMatchesTheCliAndTotalSegmentator) {
    openAbdomen();
    const Vec3 seed{16, -161.3, 364.3};
    window->sliceDock()->setFocusPoint(seed);
    SliceView* axial = window->sliceDock()->view(SliceOrientation::Axial);
    QTest::qWait(50);
    auto at = [&](Vec3 lps) {
        const auto p = axial->plane().pixelOf(lps);
        return QPointF(p[0] + 0.5, p[1] + 0.5);
    };
    newSegment("grown");

    // Grow: a seed clicked in the aorta previews, one in the air outside the range is refused.
    chooseTool(Tool::Grow);
    editor->growLo->setValue(15);
    editor->growHi->setValue(100);
    QTest::mouseClick(axial, Qt::LeftButton, {}, at(seed).toPoint());
    ASSERT_EQ(editor->seeds().size(), 1u) << editor->message().toStdString();
    ASSERT_NE(editor->shownMask(), &editor->mask()) << "previewed";
    EXPECT_GT(editor->shownMask()->count(), 1000u);
    // The slice's corner voxel: air.
    const Grid g = window->study()->volume.grid;  // the study is replaced by each edit
    const auto k = seg::voxelAt(g, seed);
    ASSERT_TRUE(k);
    ASSERT_LT(window->study()->volume.at(2, 2, (*k)[2]), 15);
    QTest::mouseClick(axial, Qt::LeftButton, {},
                      at(g.indexToLps({2, 2, double((*k)[2])})).toPoint());
    EXPECT_EQ(editor->seeds().size(), 1u);
    EXPECT_TRUE(editor->messageIsError());
    EXPECT_TRUE(editor->message().contains("outside the range")) << editor->message().toStdString();
    // Applied, it makes what the preview showed: the core's grow from the seed clicked.
    const std::size_t previewed = editor->shownMask()->count();
    const auto seedVoxel = seg::voxelAt(g, axial->lpsAtMouse(at(seed).toPoint()));
    ASSERT_TRUE(seedVoxel);
    const std::size_t byCore =
        seg::keepConnected(seg::threshold(window->study()->volume, {15, 100}), *seedVoxel).count();
    apply();
    EXPECT_EQ(voxels(), previewed) << editor->message().toStdString();
    EXPECT_EQ(voxels(), byCore);
    EXPECT_TRUE(editor->seeds().empty()) << "the seeds go with the grow they made";
    std::cout << "grow 15..100 HU from the aorta: " << voxels() << " voxels (the core " << byCore
              << ")\n";
    undo();
    EXPECT_EQ(voxels(), 0u);
    QTest::mouseClick(axial, Qt::LeftButton, {}, at(seed).toPoint());
    ASSERT_EQ(editor->seeds().size(), 1u) << editor->message().toStdString();
    QTest::mouseClick(editor->clearSeedsButton, Qt::LeftButton);
    EXPECT_TRUE(editor->seeds().empty());

    editor->maskMode->setCurrentIndex(int(SegmentEditor::MaskMode::Outside));
    editor->maskSegments->setText(
        "liver+spleen+stomach+inferior_vena_cava+portal_vein_and_splenic_vein+iliopsoas_left+"
        "iliopsoas_right+iliac_vena_left+iliac_vena_right+iliac_artery_left+iliac_artery_right");
    chooseTool(Tool::Threshold);
    editor->thresholdLoBox->setValue(15);
    editor->thresholdHiBox->setValue(100);
    apply();
    ASSERT_GT(editor->segmentValue(), 0) << editor->message().toStdString();
    chooseTool(Tool::Smooth);
    editor->smoothKind->setCurrentIndex(int(seg::Smoothing::Opening));
    editor->smoothMm->setValue(3);
    apply();
    chooseTool(Tool::Islands);
    editor->islandMode->setCurrentIndex(int(SegmentEditor::IslandMode::Clicked));
    const std::size_t opened = voxels();
    QTest::mouseClick(axial, Qt::LeftButton, {}, at(seed).toPoint());
    ASSERT_LT(voxels(), opened) << editor->message().toStdString();
    editor->maskMode->setCurrentIndex(int(SegmentEditor::MaskMode::Everywhere));
    chooseTool(Tool::Smooth);
    editor->smoothKind->setCurrentIndex(int(seg::Smoothing::Closing));
    apply();
    const std::size_t made = voxels();

    const auto cli = cliVoxels(
        {"--sample", "abdomen", "--segment-add",
         "grown:threshold=15..100:minus=liver+spleen+stomach+inferior_vena_cava+"
         "portal_vein_and_splenic_vein+iliopsoas_left+iliopsoas_right+iliac_vena_left+"
         "iliac_vena_right+iliac_artery_left+iliac_artery_right:opening=3:seed=16,-161.3,364.3:"
         "closing=3"});
    EXPECT_EQ(made, cli.at("grown"));
    seg::BitMask both = studySegmentMask(*window->study(), "aorta");
    const std::size_t aorta = both.count();
    seg::intersect(both, editor->mask());
    const double dice = 2.0 * double(both.count()) / double(aorta + made);
    EXPECT_GE(dice, 0.8);
    std::cout << "aorta in the dock: " << made << " voxels, Dice " << dice
              << " against TotalSegmentator's (15..100 HU)\n";
    QTest::mouseClick(editor->showFocusButton, Qt::LeftButton);
    EXPECT_EQ(v->settings().importance, render::ImportanceMode::Distance);
    // The whole abdomen in the hotspot, about the seed: the slices show the aorta there.
    render::ViewSettings wide = wideOpenHotspot(v->settings(), window->study()->volume);
    wide.focusPoint = seed;
    v->setSettings(wide);
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isPreparingSegments() && v->hasRenderedVolume(); },
                                kWaitMs));
    shot("editor-aorta");
}

// In the 3D view: a click with Paint puts a sphere of the brush's radius on the surface under the
// cursor (the abdomen's skin, seen from the front); a scissors shape dragged over the view's right
// half erases the part of it seen there, along the camera's rays; undone. Erase's sphere clicked
// at the centre, as the core erases it; undone. Then Margin, Hollow, Fill holes and Logical (add)
// on the whole segment.
TEST_F(SegmentEditorGuiTest, SphereBrushAndScissorsInThe3DView) {
    openAbdomen();
    newSegment("ball");
    chooseTool(Tool::Paint);
    editor->brushRadius->setValue(15);
    const QPoint c(v->width() / 2, v->height() / 2);
    const std::optional<Vec3> hit = v->surfaceAt(c);
    ASSERT_TRUE(hit) << "the skin under the view's centre";
    mouse(v, QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
    mouse(v, QEvent::MouseButtonRelease, c, Qt::LeftButton, Qt::NoButton);
    ASSERT_GT(editor->segmentValue(), 0) << editor->message().toStdString();
    const std::size_t ball = voxels();
    const Grid g = window->study()->volume.grid;  // the study is replaced by each edit
    const double expected =
        4.0 / 3.0 * M_PI * 15 * 15 * 15 / (g.spacing.x * g.spacing.y * g.spacing.z);
    EXPECT_NEAR(double(ball), expected, 0.1 * expected);
    EXPECT_LT(length(seg::maskStats(editor->mask()).centroidLps - *hit), 2.0);

    chooseTool(Tool::Scissors);
    editor->scissorsMode->setCurrentIndex(int(SegmentEditor::ScissorsMode::EraseInside));
    drag(v, {QPointF(c) + QPointF(0, -250), QPointF(c) + QPointF(400, -250),
             QPointF(c) + QPointF(400, 250), QPointF(c) + QPointF(0, 250)});
    const std::size_t cut = voxels();
    EXPECT_GT(cut, ball * 4 / 10) << editor->message().toStdString();
    EXPECT_LT(cut, ball * 6 / 10);
    // What is left lies to the screen's left of the ray through the centre.
    const std::optional<ViewRay> mid = v->viewRay(QPointF(c)),
                                 right = v->viewRay(QPointF(c) + QPointF(20, 0));
    ASSERT_TRUE(mid && right);
    EXPECT_LT(
        dot(seg::maskStats(editor->mask()).centroidLps - *hit, right->direction - mid->direction),
        0);
    std::cout << "3D: sphere " << ball << " voxels (" << expected << " expected), " << cut
              << " after the cut\n";
    undo();
    EXPECT_EQ(voxels(), ball);

    // Erase: a 6 mm sphere where the view's centre meets a surface now, as the core erases it.
    chooseTool(Tool::Erase);
    editor->brushRadius->setValue(6);
    const std::optional<Vec3> under = v->surfaceAt(c);
    ASSERT_TRUE(under);
    mouse(v, QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
    mouse(v, QEvent::MouseButtonRelease, c, Qt::LeftButton, Qt::NoButton);
    const seg::BitMask erased = editor->mask();
    seg::BitMask erasedByCore = seg::brushRegion(g, {*hit, 15, std::nullopt});
    seg::erase(erasedByCore, seg::brushRegion(g, {*under, 6, std::nullopt}));
    EXPECT_EQ(erased, erasedByCore) << editor->message().toStdString();
    EXPECT_LT(erased.count(), ball) << "the surface under the centre lies within the sphere";
    std::cout << "3D erase: " << ball - erased.count() << " voxels of the sphere erased\n";
    undo();
    EXPECT_EQ(voxels(), ball);

    // The tools on the whole segment: a 3 mm margin, a 2 mm shell, its cavity filled again (the
    // same voxels as before the shell), the liver added.
    chooseTool(Tool::Margin);
    editor->marginMm->setValue(3);
    const std::size_t byCore = seg::margin(editor->mask(), 3).count();
    apply();
    const std::size_t grown = voxels();
    EXPECT_EQ(grown, byCore) << "the core's rule, as --segment-add's margin=3";
    EXPECT_GT(grown, ball * 3 / 2);
    chooseTool(Tool::Hollow);
    editor->hollowMm->setValue(2);
    editor->hollowSide->setCurrentIndex(int(seg::ShellSide::Inside));
    apply();
    EXPECT_LT(voxels(), grown * 8 / 10);
    EXPECT_GT(voxels(), 0u);
    chooseTool(Tool::FillHoles);
    apply();
    EXPECT_EQ(voxels(), grown);
    chooseTool(Tool::Logical);
    editor->logicalOperation->setCurrentIndex(0);  // Add
    editor->logicalSegment->setCurrentIndex(editor->logicalSegment->findText("liver"));
    seg::BitMask both = editor->mask();
    seg::unite(both, studySegmentMask(*window->study(), "liver"));
    apply();
    EXPECT_EQ(voxels(), both.count());
    undo();
    EXPECT_EQ(voxels(), grown);
}

// A tumour-like blob deep in TotalSegmentator's liver, made with the mouse in the axial view: a
// 15 mm sphere brush clicked; Erase, a 8 mm disc clicked through its middle; Smooth (median
// 2 mm); a 4 mm ball painted 30 mm beside it and Islands "remove those under 1 mL"; shown as the
// focus with distance importance; Scissors "erase outside" a box over its left half and "fill
// inside" a box beside it, along the view. Each step holds the core's voxels for the same rule
// (segmentation/SegmentEditing.h) and is undone.
TEST_F(SegmentEditorGuiTest, TumourInTheLiverErasedSmoothedIslandsAndScissorsAsTheCore) {
    openAbdomen();
    const seg::BitMask liver = studySegmentMask(*window->study(), "liver");
    ASSERT_TRUE(liver.any());
    const Vec3 centre = deepInside(liver, 20);
    window->sliceDock()->setFocusPoint(centre);
    SliceView* axial = window->sliceDock()->view(SliceOrientation::Axial);
    QTest::qWait(50);
    const QPointF c = pixelAt(axial, centre);
    const Grid g = window->study()->volume.grid;  // the study is replaced by each edit
    const double voxelMm3 = g.spacing.x * g.spacing.y * g.spacing.z;
    newSegment("tumour");

    chooseTool(Tool::Paint);
    editor->brushRadius->setValue(15);
    editor->sphereBrush->setChecked(true);
    // Where the brush lands, as the view maps it when the drag is given (the window may lay its
    // docks out again while it waits after a drag, and the slice view's mapping moves with them).
    const Vec3 ballCentre = axial->lpsAtMouse(c);
    drag(axial, {c});
    ASSERT_GT(editor->segmentValue(), 0) << editor->message().toStdString();
    const seg::BitMask ball = seg::brushRegion(g, {ballCentre, 15, std::nullopt});
    EXPECT_EQ(editor->mask(), ball);
    const double sphere = 4.0 / 3.0 * M_PI * 15 * 15 * 15 / voxelMm3;
    EXPECT_NEAR(double(ball.count()), sphere, 0.1 * sphere);
    EXPECT_EQ(listVoxels(editor->segmentValue()), ball.count());

    // Erase: a disc in the slice's plane, one voxel thick.
    chooseTool(Tool::Erase);
    editor->brushRadius->setValue(8);
    editor->sphereBrush->setChecked(false);
    const Vec3 discCentre = axial->lpsAtMouse(c);
    const Vec3 discNormal = axial->plane().normal;
    drag(axial, {c});
    seg::BitMask erased = ball;
    seg::erase(erased, seg::brushRegion(g, {discCentre, 8, discNormal}));
    EXPECT_EQ(editor->mask(), erased) << editor->message().toStdString();
    const double disc = M_PI * 8 * 8 / (g.spacing.x * g.spacing.y);
    EXPECT_NEAR(double(ball.count() - erased.count()), disc, 0.15 * disc);
    undo();
    EXPECT_EQ(editor->mask(), ball);
    redo();
    EXPECT_EQ(editor->mask(), erased);

    chooseTool(Tool::Smooth);
    editor->smoothKind->setCurrentIndex(int(seg::Smoothing::Median));
    editor->smoothMm->setValue(2);
    const seg::BitMask median = seg::smooth(erased, seg::Smoothing::Median, 2);
    ASSERT_NE(median, erased) << "a median that changes nothing tests nothing";
    apply();
    EXPECT_EQ(editor->mask(), median) << editor->message().toStdString();
    undo();
    EXPECT_EQ(editor->mask(), erased);
    redo();
    EXPECT_EQ(editor->mask(), median);

    // A 4 mm ball (0.27 mL) beside it, then the islands under 1 mL removed: the tumour stays.
    chooseTool(Tool::Paint);
    editor->brushRadius->setValue(4);
    editor->sphereBrush->setChecked(true);
    drag(axial, {c + QPointF(30 / axial->plane().mmPerPixel, 0)});
    const seg::BitMask withIsland = editor->mask();
    EXPECT_GT(withIsland.count(), median.count());
    chooseTool(Tool::Islands);
    editor->islandMode->setCurrentIndex(int(SegmentEditor::IslandMode::Small));
    EXPECT_TRUE(editor->islandMinMl->isEnabled());
    editor->islandMinMl->setValue(1);
    apply();
    EXPECT_EQ(editor->mask(), seg::removeSmallIslands(withIsland, 1));
    EXPECT_EQ(editor->mask(), median);
    undo();
    EXPECT_EQ(editor->mask(), withIsland);
    redo();
    EXPECT_EQ(editor->mask(), median);
    const double ml = double(median.count()) * voxelMm3 / 1000;
    std::cout << "tumour: sphere " << ball.count() << " voxels (" << sphere << " expected), "
              << erased.count() << " after the disc erased, " << median.count()
              << " after the median (" << ml << " mL); spacing " << g.spacing.x << " x "
              << g.spacing.y << " x " << g.spacing.z << " mm\n";

    QTest::mouseClick(editor->showFocusButton, Qt::LeftButton);
    EXPECT_EQ(v->settings().importance, render::ImportanceMode::Distance);
    EXPECT_TRUE(std::any_of(
        v->settings().layers.begin(), v->settings().layers.end(), [&](const render::Layer& l) {
            return l.role == render::LayerRole::Focus &&
                   l.segments == std::vector<int>{editor->segmentValue()} && l.visible;
        }));
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isPreparingSegments() && v->hasRenderedVolume(); },
                                kWaitMs));
    shot("editor-liver-tumour-as-shown");  // the hotspot as Show as focus leaves it
    render::ViewSettings wide = wideOpenHotspot(v->settings(), window->study()->volume);
    wide.focusPoint = centre;  // the slices through the tumour
    v->setSettings(wide);
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isPreparingSegments() && v->hasRenderedVolume(); },
                                kWaitMs));
    shot("editor-liver-tumour");

    // Margin -3 mm: the core's shrink.
    chooseTool(Tool::Margin);
    editor->marginMm->setValue(-3);
    const seg::BitMask shrunk = seg::margin(median, -3);
    apply();
    EXPECT_EQ(editor->mask(), shrunk) << editor->message().toStdString();
    EXPECT_LT(shrunk.count(), median.count());
    undo();
    EXPECT_EQ(editor->mask(), median);

    // Scissors. Sides of 48 px: each of the drag's moves is 6 px, so every corner is a point of
    // the shape (points under 3 px apart are dropped); the boxes' sides miss the voxel centres.
    chooseTool(Tool::Scissors);
    editor->scissorsMode->setCurrentIndex(int(SegmentEditor::ScissorsMode::EraseOutside));
    const double s = 48;
    const QPointF left = c + QPointF(0.37, 0.29);
    const std::vector<QPointF> half = {left + QPointF(-s, -s), left + QPointF(0, -s),
                                       left + QPointF(0, s), left + QPointF(-s, s)};
    // Each shape as the view maps it when the drag is given (as the brush's centre above).
    const seg::ScissorsShape halfShape = sliceShape(axial, half);
    drag(axial, half);
    seg::BitMask kept = median;
    seg::intersect(kept, seg::scissorsRegion(g, halfShape));
    EXPECT_EQ(editor->mask(), kept) << editor->message().toStdString();
    EXPECT_GT(kept.count(), median.count() * 3 / 10);
    EXPECT_LT(kept.count(), median.count() * 7 / 10);
    undo();
    EXPECT_EQ(editor->mask(), median);

    editor->scissorsMode->setCurrentIndex(int(SegmentEditor::ScissorsMode::FillInside));
    const QPointF away = c + QPointF(1.5 * s + 0.37, 0.29);
    const std::vector<QPointF> box = {away + QPointF(-s / 2, -s / 2), away + QPointF(s / 2, -s / 2),
                                      away + QPointF(s / 2, s / 2), away + QPointF(-s / 2, s / 2)};
    const seg::ScissorsShape boxShape = sliceShape(axial, box);
    const double sideMm = s * axial->plane().mmPerPixel;
    drag(axial, box);
    const seg::BitMask prism = seg::scissorsRegion(g, boxShape);
    seg::BitMask filled = median;
    seg::unite(filled, prism);
    EXPECT_EQ(editor->mask(), filled) << editor->message().toStdString();
    // The box's area on every slice along the view.
    const double column = sideMm * sideMm / (g.spacing.x * g.spacing.y) * g.dims[2];
    EXPECT_NEAR(double(prism.count()), column, 0.05 * column);
    std::cout << "scissors: " << kept.count() << " kept outside the half box, a prism of "
              << prism.count() << " voxels filled (" << column << " expected)\n";
    undo();
    EXPECT_EQ(editor->mask(), median);
    EXPECT_EQ(listVoxels(editor->segmentValue()), median.count());
}

// Masking (docs/SEGMENT-EDITOR.md): a 20 mm sphere brushed on the liver's edge with "inside the
// segments: liver" sets only its voxels in the liver; with "within" a value range too, only those
// of them within it. Each as the core's masking (seg::EditMask) makes it, and undone. Between
// them, the whole sphere with Logical subtract and intersect of the liver.
TEST_F(SegmentEditorGuiTest, MaskingInsideTheLiverAndAValueRangeAsTheCore) {
    openAbdomen();
    const seg::BitMask liver = studySegmentMask(*window->study(), "liver");
    ASSERT_TRUE(liver.any());
    const Grid g = window->study()->volume.grid;
    const auto deep = seg::voxelAt(g, deepInside(liver, 20));
    ASSERT_TRUE(deep);
    std::array<int, 3> e = *deep;  // along i to the liver's edge
    while (e[0] + 1 < g.dims[0] && liver.get(e[0] + 1, e[1], e[2]))
        ++e[0];
    const Vec3 edge = g.indexToLps({double(e[0]), double(e[1]), double(e[2])});
    window->sliceDock()->setFocusPoint(edge);
    SliceView* axial = window->sliceDock()->view(SliceOrientation::Axial);
    QTest::qWait(50);
    const QPointF at = pixelAt(axial, edge);
    newSegment("masked");
    editor->maskMode->setCurrentIndex(int(SegmentEditor::MaskMode::Inside));
    editor->maskSegments->setText("liver");
    chooseTool(Tool::Paint);
    editor->brushRadius->setValue(20);
    editor->sphereBrush->setChecked(true);
    const Vec3 brushAt = axial->lpsAtMouse(at);  // as the view maps it at the drag
    drag(axial, {at});
    ASSERT_GT(editor->segmentValue(), 0) << editor->message().toStdString();
    const seg::BitMask region = seg::brushRegion(g, {brushAt, 20, std::nullopt});
    seg::BitMask inLiver = region;
    seg::intersect(inLiver, liver);
    EXPECT_EQ(editor->mask(), inLiver);
    EXPECT_GT(inLiver.count(), region.count() / 5);
    EXPECT_LT(inLiver.count(), region.count() * 4 / 5);
    undo();
    EXPECT_EQ(voxels(), 0u);

    // Everywhere, the whole sphere; Logical subtract and intersect with the liver, each undone.
    editor->maskMode->setCurrentIndex(int(SegmentEditor::MaskMode::Everywhere));
    drag(axial, {at});
    EXPECT_EQ(editor->mask(), region);
    chooseTool(Tool::Logical);
    const int liverRow = editor->logicalSegment->findText("liver");
    ASSERT_GE(liverRow, 0);
    editor->logicalSegment->setCurrentIndex(liverRow);
    editor->logicalOperation->setCurrentIndex(1);  // Subtract
    apply();
    seg::BitMask outside = region;
    seg::subtract(outside, liver);
    EXPECT_EQ(editor->mask(), outside) << editor->message().toStdString();
    EXPECT_EQ(outside.count() + inLiver.count(), region.count());
    undo();
    EXPECT_EQ(editor->mask(), region);
    editor->logicalOperation->setCurrentIndex(2);  // Intersect
    apply();
    EXPECT_EQ(editor->mask(), inLiver) << editor->message().toStdString();
    undo();
    EXPECT_EQ(editor->mask(), region);
    undo();
    EXPECT_EQ(voxels(), 0u);
    chooseTool(Tool::Paint);
    editor->maskMode->setCurrentIndex(int(SegmentEditor::MaskMode::Inside));

    // The range from the median of those voxels up: about half of them.
    const Volume& volume = window->study()->volume;
    const int lo = medianValue(volume, inLiver);
    editor->maskRange->setChecked(true);
    editor->maskLo->setValue(lo);
    editor->maskHi->setValue(editor->maskHi->maximum());
    ASSERT_EQ(editor->maskLo->value(), lo);
    drag(axial, {at});
    seg::BitMask inRange = inLiver;
    seg::intersect(inRange,
                   seg::threshold(window->study()->volume, {double(lo), editor->maskHi->value()}));
    EXPECT_EQ(editor->mask(), inRange) << editor->message().toStdString();
    EXPECT_GT(inRange.count(), inLiver.count() * 3 / 10);
    EXPECT_LT(inRange.count(), inLiver.count() * 8 / 10);
    std::cout << "masking: sphere " << region.count() << " voxels, " << inLiver.count()
              << " in the liver, " << inRange.count() << " of them at " << lo << " HU and up\n";
    undo();
    EXPECT_EQ(voxels(), 0u);
}

// A segment made in the dock, exported as DICOM-SEG and sent to a DICOMweb archive (STOW-RS):
// Orthanc, started here on loopback, holds it in the chest's study as a SEG series.
TEST_F(SegmentEditorGuiTest, ExportedSegmentationSentByStowRs) {
    const fs::path d = outDir("stow");
    test::Orthanc orthanc((d / "orthanc").string());
    if (!orthanc.skipReason().empty())
        GTEST_SKIP() << orthanc.skipReason();
    ASSERT_TRUE(orthanc.problem().empty()) << orthanc.problem();
    ArchiveNode web;
    web.name = "Test DICOMweb";
    web.kind = ArchiveNode::Kind::DicomWeb;
    web.url = orthanc.dicomWebUrl();
    web.timeoutSeconds = 10;
    saveArchiveNodes({web});

    StudyRequest chest;
    chest.dicomFolder = chestSeries().string();
    open(chest);
    newSegment("bone");
    chooseTool(Tool::Threshold);
    editor->thresholdLoBox->setValue(200);
    editor->thresholdHiBox->setValue(3000);
    apply();
    ASSERT_GT(editor->segmentValue(), 0) << editor->message().toStdString();
    const std::string studyUid = window->study()->volume.study.studyUid;
    EXPECT_EQ(orthanc.instancesOfStudy(studyUid), 0u);

    QSignalSpy sent(window->archiveSender(), &ArchiveSender::sent);
    QSignalSpy failed(window->archiveSender(), &ArchiveSender::sendFailed);
    ASSERT_TRUE(window->exportSegmentation(QString::fromStdString((d / "bone-seg.dcm").string()),
                                           "Test DICOMweb"))
        << window->lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return sent.count() + failed.count() > 0; }, 30000));
    ASSERT_EQ(failed.count(), 0) << failed.front().front().toString().toStdString();
    EXPECT_EQ(orthanc.instancesOfStudy(studyUid), 1u);
    const test::HttpReply series = test::http(
        orthanc.httpPort(), "GET", "/studies/" + orthanc.studyId(studyUid) + "/series?expand");
    EXPECT_NE(series.body.find("\"SEG\""), std::string::npos) << series.body;
    const test::HttpReply instances = test::http(
        orthanc.httpPort(), "GET", "/studies/" + orthanc.studyId(studyUid) + "/instances?expand");
    EXPECT_NE(instances.body.find(sent.front().front().toString().toStdString()), std::string::npos)
        << "the instance sent is the one stored";
    QFile::remove(archiveNodesFile());
}

}  // namespace
}  // namespace clearview::app
