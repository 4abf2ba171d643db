// The window under Xvfb (as tests/app/GuiTest.cpp): segmentations opened from the File menu for
// the study shown, the segment list (all segments with their volumes in ml, search, sorting), a
// segment's colour reaching the rendered pixels, a label map that does not fit the study refused
// with a dialog, and Edit > Undo/Redo of the camera, a layer and a segment's colour.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QDoubleSpinBox>
#include <QHeaderView>
#include <QLineEdit>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QSignalSpy>
#include <QTableView>
#include <QTest>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "GuiTestMain.h"
#include "ShownWindow.h"
#include "app/common/SegmentColors.h"
#include "app/common/SegmentSidecar.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/MainWindow.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/UndoHistory.h"
#include "app/gui/Viewport.h"
#include "io/VolumeReaders.h"
#include "support/ImageCompare.h"

namespace clearview::app {
namespace {

const std::string kCt = "labels/totalseg-abdomen-ct.nii.gz";
const std::string kMap = "labels/totalseg-abdomen-seg.nii.gz";
const std::string kNames = "labels/totalsegmentator-v2-total-names.tsv";
// The dcmqi liver label map: made on another patient's CT, nowhere near this abdomen.
const std::string kForeignMap = "seg/dcmqi/liver_seg.nrrd";

QAction* actionNamed(QWidget* window, const QString& text) {
    for (QAction* a : window->findChildren<QAction*>())
        if (QString(a->text()).remove('&') == text)
            return a;
    return nullptr;
}

struct Truth {
    std::map<int, std::size_t> voxels;  // counted here, from the file
    std::map<int, std::string> names;
    double voxelMl = 0;
};

Truth truthOf(const std::string& mapPath, const std::string& namesPath) {
    Truth t;
    const LabelMap m = io::readLabelMap(mapPath);
    for (uint16_t v : m.labels)
        if (v)
            ++t.voxels[v];
    t.voxelMl = m.grid.spacing.x * m.grid.spacing.y * m.grid.spacing.z / 1000.0;
    std::ifstream in(namesPath);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream row(line);
        int value = 0;
        std::string name;
        if (row >> value && std::getline(row >> std::ws, name))
            t.names[value] = name;
    }
    return t;
}

class SegmentListGuiTest : public ::testing::Test {
  protected:
    void SetUp() override {
        REQUIRE_SHARED_DATA();  // every case opens the shared abdomen and its label maps
        QCoreApplication::setAttribute(Qt::AA_DontUseNativeDialogs);
        showMainWindow(window, QSize(1300, 900));
        if (IsSkipped() || HasFatalFailure())
            return;
        v = window->viewport();
        list = window->findChild<SegmentList*>("segmentList");
        ASSERT_NE(list, nullptr);
    }

    void openCtAlone() {
        QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
        window->openStudy(StudyRequest{"", "", test::sharedData(kCt), "", "", "", false, {}});
        ASSERT_TRUE(
            QTest::qWaitFor([&] { return loaded.count() > 0 && v->hasRenderedVolume(); }, kWaitMs))
            << window->lastError().toStdString();
    }

    // What File > Open Segmentation... does with the two files its dialogs return (the action is
    // there; the dialogs themselves are not driven here).
    void openFromMenu(const std::string& map, const std::string& names) {
        ASSERT_NE(actionNamed(window.get(), "Open Segmentation..."), nullptr);
        QSignalSpy opened(window.get(), &MainWindow::segmentationOpened);
        window->openSegmentation(QString::fromStdString(test::sharedData(map)),
                                 QString::fromStdString(test::sharedData(names)));
        ASSERT_TRUE(QTest::qWaitFor([&] { return opened.count() > 0; }, kWaitMs))
            << window->lastError().toStdString();
        ASSERT_TRUE(QTest::qWaitFor([&] { return v->hasRenderedVolume(); }, kWaitMs));
    }

    // The segment list's rows as shown (filtered and sorted), column `c`, role `role`.
    std::vector<QVariant> shownColumn(int c, int role = SegmentTableModel::kSortRole) const {
        std::vector<QVariant> out;
        for (int r = 0; r < list->filter()->rowCount(); ++r)
            out.push_back(list->filter()->index(r, c).data(role));
        return out;
    }

    void openWideHotspot() {
        v->setSettings(wideOpenHotspot(v->settings(), window->study()->volume));
    }

    // The label value of the list's segment named `name`; 0 when there is none.
    int valueNamed(const std::string& name) const {
        for (const Segment& s : list->segments())
            if (s.name == name)
                return s.value;
        return 0;
    }

    std::unique_ptr<MainWindow> window;
    Viewport* v = nullptr;
    SegmentList* list = nullptr;
};

TEST_F(SegmentListGuiTest, OpenedFromTheMenuTheListShowsEverySegmentWithItsVolume) {
    openCtAlone();
    ASSERT_FALSE(window->study()->labels);
    EXPECT_EQ(list->model()->rowCount(), 0);
    openFromMenu(kMap, kNames);
    ASSERT_TRUE(window->study()->labels);
    const Truth truth = truthOf(test::sharedData(kMap), test::sharedData(kNames));
    ASSERT_GT(truth.voxels.size(), 50u);  // the 117-class map of a whole abdomen
    ASSERT_EQ(list->model()->rowCount(), int(truth.voxels.size()));
    ASSERT_EQ(list->filter()->rowCount(), int(truth.voxels.size()));
    for (int r = 0; r < list->model()->rowCount(); ++r) {
        auto cell = [&](int c, int role = Qt::DisplayRole) {
            return list->model()->index(r, c).data(role);
        };
        const int value = cell(SegmentTableModel::Label).toInt();
        ASSERT_TRUE(truth.voxels.count(value)) << value;
        EXPECT_EQ(cell(SegmentTableModel::Name).toString().toStdString(), truth.names.at(value));
        EXPECT_EQ(cell(SegmentTableModel::Voxels).toULongLong(), truth.voxels.at(value));
        const double ml = double(truth.voxels.at(value)) * truth.voxelMl;
        EXPECT_NEAR(cell(SegmentTableModel::Volume, SegmentTableModel::kSortRole).toDouble(), ml,
                    1e-9 * ml);
        EXPECT_NEAR(cell(SegmentTableModel::Volume).toString().toDouble(), ml,
                    ml < 10 ? 0.005 : 0.05)
            << truth.names.at(value);
    }
    // The list is tall enough for many rows at once, not four.
    QTableView* table = list->view();
    EXPECT_GE(table->rowAt(table->viewport()->height() - 2), 15)
        << "rows visible: " << table->rowAt(table->viewport()->height() - 2);
    // Default colours from the anatomical table by name: the liver as Slicer's terminology has it
    // (221 130 101), deepened to stand apart from the skin's colour (app/common/SegmentColors.h).
    const Segment* liver = nullptr;
    for (const auto& [value, name] : truth.names)
        if (name == "liver")
            liver = list->segment(value);
    ASSERT_NE(liver, nullptr);
    EXPECT_EQ(*anatomicalColor("liver"), (std::array<uint8_t, 3>{221, 130, 101}));
    EXPECT_EQ(liver->color, apartFromSkin(*anatomicalColor("liver")));
    EXPECT_GE(colorDifference(liver->color, kSkinReference), kMinSkinContrast - 1);
    if (const char* shots = std::getenv("CV_SEGMENT_SHOTS")) {  // pictures to look at
        window->grab().save(QString(shots) + "/segment-list-117.png");
        QTest::keyClicks(list->searchBox(), "vertebrae");
        QTest::qWait(100);
        window->grab().save(QString(shots) + "/segment-list-search.png");
    }
}

TEST_F(SegmentListGuiTest, SearchKeepsTheMatchingRowsAndSortingByVolumeOrdersThem) {
    openCtAlone();
    openFromMenu(kMap, kNames);
    const Truth truth = truthOf(test::sharedData(kMap), test::sharedData(kNames));
    std::size_t kidneys = 0;
    for (const auto& [value, n] : truth.voxels)
        kidneys += truth.names.at(value).find("kidney") != std::string::npos ? 1 : 0;
    ASSERT_GE(kidneys, 2u);
    QTest::keyClicks(list->searchBox(), "Kidney");
    ASSERT_EQ(list->filter()->rowCount(), int(kidneys));
    for (const QVariant& name : shownColumn(SegmentTableModel::Name, Qt::DisplayRole))
        EXPECT_TRUE(name.toString().contains("kidney")) << name.toString().toStdString();
    list->searchBox()->clear();
    QTest::keyClicks(list->searchBox(), "small bowel");  // spaces match the names' '_'
    ASSERT_EQ(list->filter()->rowCount(), 1);
    EXPECT_EQ(shownColumn(SegmentTableModel::Name, Qt::DisplayRole)[0].toString(), "small_bowel");
    list->searchBox()->clear();
    EXPECT_EQ(list->filter()->rowCount(), int(truth.voxels.size()));

    // A click on the volume's header sorts by volume, smallest first; a second, largest first.
    QHeaderView* header = list->view()->horizontalHeader();
    const QPoint at(header->sectionViewportPosition(SegmentTableModel::Volume) + 5,
                    header->height() / 2);
    QTest::mouseClick(header->viewport(), Qt::LeftButton, {}, at);
    std::vector<QVariant> ml = shownColumn(SegmentTableModel::Volume);
    ASSERT_EQ(ml.size(), truth.voxels.size());
    for (std::size_t i = 1; i < ml.size(); ++i)
        ASSERT_LE(ml[i - 1].toDouble(), ml[i].toDouble()) << "row " << i;
    std::size_t largest = 0;
    for (const auto& [value, n] : truth.voxels)
        largest = std::max(largest, n);
    QTest::mouseClick(header->viewport(), Qt::LeftButton, {}, at);
    ml = shownColumn(SegmentTableModel::Volume);
    for (std::size_t i = 1; i < ml.size(); ++i)
        ASSERT_GE(ml[i - 1].toDouble(), ml[i].toDouble()) << "row " << i;
    EXPECT_NEAR(ml.front().toDouble(), double(largest) * truth.voxelMl, 1e-6);
    // And by name, alphabetically.
    list->view()->sortByColumn(SegmentTableModel::Name, Qt::AscendingOrder);
    const std::vector<QVariant> names = shownColumn(SegmentTableModel::Name);
    for (std::size_t i = 1; i < names.size(); ++i)
        ASSERT_LE(names[i - 1].toString(), names[i].toString());
}

TEST_F(SegmentListGuiTest, ASegmentsColourAndOpacityReachTheRenderedPixels) {
    openCtAlone();
    openFromMenu(kMap, kNames);
    openWideHotspot();
    const int liver = valueNamed("liver");
    ASSERT_NE(list->segment(liver), nullptr);
    ASSERT_EQ(list->segment(liver)->name, "liver");
    list->model()->setData(
        list->model()->index(list->model()->rowOf(liver), SegmentTableModel::Shown), Qt::Checked,
        Qt::CheckStateRole);
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isPreparingSegments(); }, kWaitMs));
    // Blue pixels: the liver's default colour is a warm brown, the skin and bone have none.
    auto bluish = [](const QImage& frame) {
        int n = 0;
        for (int y = 0; y < frame.height(); ++y)
            for (int x = 0; x < frame.width(); ++x) {
                const QColor c = frame.pixelColor(x, y);
                n += c.blue() > c.red() + 60 && c.blue() > c.green() + 30 ? 1 : 0;
            }
        return n;
    };
    const QImage brown = v->grabFramebuffer();
    const int before = bluish(brown);
    list->setSegmentColor(liver, {20, 60, 255});
    const render::Layer& shown = v->settings().layers.back();
    ASSERT_EQ(shown.segments, std::vector<int>{liver});
    EXPECT_NEAR(shown.color[2], 1.0f, 1e-6);
    const QImage blue = v->grabFramebuffer();
    const int after = bluish(blue);
    EXPECT_GT(after, before + 2000) << "the liver is drawn in its new colour";
    // Half opaque: the liver still shows, but no longer hides what lies behind it.
    list->setSegmentOpacity(liver, 0.5f);
    EXPECT_FLOAT_EQ(v->settings().layers.back().opacity, 0.5f);
    const QImage half = v->grabFramebuffer();
    EXPECT_NE(half, blue);
    const int halfBlue = bluish(half);
    EXPECT_GT(halfBlue, 0);
    EXPECT_LT(halfBlue, after);
    // The slice views' label overlay takes the colours too: the axial slice through the liver's
    // centre is blue where the liver is, and no longer once the liver is red.
    const LabelMap& map = *window->study()->labels;
    Vec3 sum{0, 0, 0};
    double count = 0;
    for (int k = 0; k < map.grid.dims[2]; ++k)
        for (int j = 0; j < map.grid.dims[1]; ++j)
            for (int i = 0; i < map.grid.dims[0]; ++i)
                if (map.labels[map.grid.linearIndex(i, j, k)] == liver) {
                    sum = sum + Vec3{double(i), double(j), double(k)};
                    ++count;
                }
    ASSERT_GT(count, 0);
    const Vec3 centre = map.grid.indexToLps(sum * (1 / count));
    SliceView* axial = window->sliceDock()->view(SliceOrientation::Axial);
    auto throughLiver = [&] {  // a style change moves the slices back to the hotspot
        window->sliceDock()->setFocusPoint(centre);
        return bluish(axial->image());
    };
    list->setSegmentOpacity(liver, 1.0f);
    const int blueSlice = throughLiver();
    list->setSegmentColor(liver, {230, 40, 20});
    const int redSlice = throughLiver();
    EXPECT_GT(blueSlice, redSlice + 200) << "the overlay shows the segment's colour";
    list->setSegmentColor(liver, {20, 60, 255});
    if (const char* shots = std::getenv("CV_SEGMENT_SHOTS")) {
        list->setSegmentOpacity(liver, 1.0f);
        v->grabFramebuffer();
        window->grab().save(QString(shots) + "/custom-colour-window.png");
        v->grabFramebuffer().save(QString(shots) + "/custom-colour-render.png");
    }
}

TEST_F(SegmentListGuiTest, ALabelMapOfAnotherGridIsRefusedAndTheOldOneStays) {
    openCtAlone();
    openFromMenu(kMap, kNames);
    const Study* before = window->study();
    const std::size_t segments = before->labels->segments.size();
    const int rows = list->model()->rowCount();
    QSignalSpy failed(window.get(), &MainWindow::loadFailed);
    window->openSegmentation(QString::fromStdString(test::sharedData(kForeignMap)));
    ASSERT_TRUE(QTest::qWaitFor([&] { return failed.count() > 0; }, kWaitMs));
    const QString error = window->lastError();
    EXPECT_TRUE(error.contains("liver_seg.nrrd")) << error.toStdString();
    EXPECT_TRUE(error.contains("does not overlap")) << error.toStdString();
    EXPECT_TRUE(error.contains("the volume: 122 x 101 x 112 voxels")) << error.toStdString();
    bool dialog = false;
    for (QMessageBox* box : window->findChildren<QMessageBox*>())
        dialog = dialog || (box->isVisible() && box->text() == error);
    EXPECT_TRUE(dialog) << "a dialog names the file and what differs";
    EXPECT_EQ(window->study(), before) << "the study and its segmentation stay as they were";
    EXPECT_EQ(window->study()->labels->segments.size(), segments);
    EXPECT_EQ(window->study()->labels->sourcePath, test::sharedData(kMap));
    EXPECT_EQ(list->model()->rowCount(), rows);
}

TEST_F(SegmentListGuiTest, SavedNamesAndColoursReadBackAndASecondMapReplacesTheFirst) {
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return loaded.count() > 0 && v->hasRenderedVolume(); }, kWaitMs));
    openWideHotspot();
    const int spleen = 1, liver = 5;
    ASSERT_EQ(list->segment(liver)->name, "liver");
    window->layersPanel()->addSegmentLayer(liver);
    window->layersPanel()->addSegmentLayer(spleen);
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isPreparingSegments(); }, kWaitMs));
    list->setSegmentColor(liver, {10, 20, 250});

    // File > Save Segment Names and Colours: a Slicer segmentation that reads back as it was.
    const std::filesystem::path dir = std::filesystem::path(test::outputDir()) / "segment-list";
    std::filesystem::create_directories(dir);
    const std::string saved = (dir / "abdomen.seg.nrrd").string();
    std::filesystem::remove(saved);
    ASSERT_TRUE(window->saveSegmentNames(QString::fromStdString(saved)))
        << window->lastError().toStdString();
    const LabelMap back = io::readLabelMap(saved);
    const std::vector<Segment> shown = list->segments();
    ASSERT_EQ(back.segments.size(), shown.size());
    for (std::size_t i = 0; i < shown.size(); ++i) {
        EXPECT_EQ(back.segments[i].value, shown[i].value);
        EXPECT_EQ(back.segments[i].name, shown[i].name);
        EXPECT_EQ(back.segments[i].color, shown[i].color) << shown[i].name;
    }
    EXPECT_EQ(back.labels, window->study()->labelsAsStored->labels);
    // Never over an input: the label map opened is refused.
    EXPECT_FALSE(window->saveSegmentNames(
        QString::fromStdString(window->study()->labelsAsStored->sourcePath)));
    EXPECT_TRUE(window->lastError().contains("refusing to write over it"))
        << window->lastError().toStdString();

    // A map of the liver alone replaces the one shown: the spleen's layer goes, the liver's stays
    // (in its colour from the new map), the list and the readouts belong to the new map.
    const std::string liverOnly = (dir / "liver-only.seg.nrrd").string();
    {
        LabelMap m = *window->study()->labelsAsStored;
        for (uint16_t& l : m.labels)
            l = l == liver ? uint16_t(liver) : 0;
        Segment s = *m.find(liver);
        s.color = {200, 40, 40};
        std::filesystem::remove(liverOnly);
        writeSegNrrd(liverOnly, m, {s});
    }
    QSignalSpy opened(window.get(), &MainWindow::segmentationOpened);
    QSignalSpy refused(v, &Viewport::settingsRefused);
    window->openSegmentation(QString::fromStdString(liverOnly));
    ASSERT_TRUE(QTest::qWaitFor([&] { return opened.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return v->hasRenderedVolume() && !v->isPreparingSegments(); },
                                kWaitMs));
    EXPECT_EQ(list->model()->rowCount(), 1);
    EXPECT_EQ(window->study()->labels->segments.size(), 1u);
    std::vector<render::Layer> segmentLayers;
    for (const render::Layer& l : v->settings().layers)
        if (l.source == render::LayerSource::Segment)
            segmentLayers.push_back(l);
    ASSERT_EQ(segmentLayers.size(), 1u);
    EXPECT_EQ(segmentLayers[0].segments, std::vector<int>{liver});
    EXPECT_NEAR(segmentLayers[0].color[0], 200 / 255.0f, 1e-6);
    EXPECT_EQ(window->layersPanel()->layers(), v->settings().layers);
    EXPECT_EQ(refused.count(), 0) << window->lastError().toStdString();
    const QImage frame = v->grabFramebuffer();
    int red = 0;
    for (int y = 0; y < frame.height(); ++y)
        for (int x = 0; x < frame.width(); ++x) {
            const QColor c = frame.pixelColor(x, y);
            red += c.red() > c.green() + 80 && c.red() > c.blue() + 80 ? 1 : 0;
        }
    EXPECT_GT(red, 1000) << "the liver of the new map is drawn";
}

TEST_F(SegmentListGuiTest, UndoAndRedoRestoreTheCameraALayerAndASegmentsColourExactly) {
    openCtAlone();
    openFromMenu(kMap, kNames);
    UndoHistory* history = window->undoHistory();
    QAction* undo = window->findChild<QAction*>("undoAction");
    QAction* redo = window->findChild<QAction*>("redoAction");
    ASSERT_TRUE(undo && redo);
    EXPECT_EQ(undo->shortcut(), QKeySequence(QKeySequence::Undo));
    EXPECT_EQ(redo->shortcut(), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
    EXPECT_FALSE(history->canUndo()) << "a new study starts a new history";

    // The camera: View > Left, then a turn by the mouse; undo twice, redo twice.
    const render::ViewSettings start = v->settings();
    actionNamed(window.get(), "Left")->trigger();
    ASSERT_EQ(v->settings().camera.view, render::ViewDirection::Left);
    history->settle();
    const render::ViewSettings left = v->settings();
    const QPoint mid(v->width() / 2, v->height() / 2);
    QTest::mousePress(v, Qt::LeftButton, {}, mid);
    for (int i = 1; i <= 8; ++i)
        QTest::mouseMove(v, mid + QPoint(12 * i, 4 * i));
    QTest::mouseRelease(v, Qt::LeftButton, {}, mid + QPoint(96, 32));
    ASSERT_NE(v->settings().camera, left.camera) << "the drag turned the camera";
    const render::CameraSettings turned = v->settings().camera;
    ASSERT_TRUE(QTest::qWaitFor([&] { return history->stack()->count() == 2; }, 5000))
        << "a drag is one step: " << history->stack()->count();
    undo->trigger();
    EXPECT_EQ(v->settings().camera, left.camera);
    undo->trigger();
    EXPECT_EQ(v->settings().camera, start.camera);
    EXPECT_EQ(v->settings().layers, start.layers);
    redo->trigger();
    EXPECT_EQ(v->settings().camera, left.camera);
    redo->trigger();
    EXPECT_EQ(v->settings().camera, turned);

    // A layer edited in the Layers panel (the bone iso-value), and a segment's colour.
    auto* layerList = window->layersPanel()->findChild<QListWidget*>("layerList");
    ASSERT_TRUE(layerList);
    layerList->setCurrentRow(1);
    auto* iso = window->layersPanel()->findChild<QDoubleSpinBox*>("isoValue");
    const std::vector<render::Layer> layersBefore = v->settings().layers;
    iso->setValue(650);
    ASSERT_EQ(v->settings().layers[1].isoHu, 650);
    history->settle();
    const int liver = valueNamed("liver");
    ASSERT_NE(list->segment(liver), nullptr);
    const std::array<uint8_t, 3> liverColour = list->segment(liver)->color;
    list->setSegmentColor(liver, {0, 200, 0});
    history->settle();
    undo->trigger();
    EXPECT_EQ(list->segment(liver)->color, liverColour);
    EXPECT_EQ(v->settings().layers[1].isoHu, 650);
    undo->trigger();
    EXPECT_EQ(v->settings().layers, layersBefore);
    EXPECT_EQ(window->layersPanel()->layers(), layersBefore) << "the panel shows what was undone";
    redo->trigger();
    EXPECT_EQ(v->settings().layers[1].isoHu, 650);
    redo->trigger();
    EXPECT_EQ(list->segment(liver)->color, (std::array<uint8_t, 3>{0, 200, 0}));
    EXPECT_FALSE(history->canRedo());

    // A hotspot that follows the mouse is no step.
    const int steps = history->stack()->count();
    QTest::mouseMove(v, mid + QPoint(-30, 10));
    QTest::mouseMove(v, mid + QPoint(30, -10));
    history->settle();
    EXPECT_EQ(history->stack()->count(), steps);
}

}  // namespace
}  // namespace clearview::app
