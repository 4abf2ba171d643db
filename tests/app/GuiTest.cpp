// The real window under Xvfb: it opens the sample, the hotspot follows the mouse, bad input shows
// a dialog and keeps what was shown.
#include <gtest/gtest.h>

#include <QApplication>
#include <QSignalBlocker>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QStatusBar>
#include <QSurfaceFormat>
#include <QTest>
#include <QThread>
#include <QTimer>
#include <QWheelEvent>
#include <QWindow>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <QAction>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QListWidget>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QRegularExpression>
#include <QTableWidget>
#include <QTextBrowser>
#include <QToolBar>
#include <map>
#include <optional>

#include <filesystem>
#include <fstream>

#include <QCheckBox>
#include "GuiTestMain.h"
#include "ShownWindow.h"
#include "app/common/PngFile.h"
#include "app/common/Presets.h"
#include "app/common/RenderSetup.h"
#include "app/common/Session.h"
#include "app/common/SettingsSchema.h"
#include "app/gui/BackgroundTask.h"
#include "app/gui/CropPanel.h"
#include "app/gui/HistogramSlider.h"
#include "app/gui/LayersPanel.h"
#include "app/gui/MainWindow.h"
#include "app/gui/SegmentList.h"
#include "app/gui/SeriesBrowser.h"
#include "app/gui/SettingWidgets.h"
#include "app/gui/SliceView.h"
#include "app/gui/StatusField.h"
#include "app/gui/StudyInfo.h"
#include "app/gui/Viewport.h"
#include "render/Camera.h"
#include "render/Stages.h"
#include "support/DicomChecks.h"
#include "support/HostileCorpus.h"
#include "support/HostileDicom.h"
#include "support/ImageCompare.h"
#include "support/RunCli.h"

namespace clearview::app {
namespace {

// Press `button` at `from`, move by `by` with it held (QTest's mouseMove carries no buttons),
// release there.
void drag(QWidget* w, Qt::MouseButton button, QPoint from, QPoint by) {
    QTest::mousePress(w, button, Qt::NoModifier, from);
    const QPointF to(from + by);
    QMouseEvent move(QEvent::MouseMove, to, w->mapToGlobal(to), Qt::NoButton, button,
                     Qt::NoModifier);
    QApplication::sendEvent(w, &move);
    QTest::mouseRelease(w, button, Qt::NoModifier, from + by);
}

class GuiTest : public ::testing::Test {
  protected:
    void SetUp() override { showMainWindow(window); }
    void openHead() {
        QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
        window->openStudy(StudyRequest{});
        ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
            << window->lastError().toStdString();
        ASSERT_TRUE(
            QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    }
    std::unique_ptr<MainWindow> window;
};

TEST_F(GuiTest, ShowsTheBundledSample) {
    openHead();
    const QImage img = window->viewport()->grabFramebuffer();
    ASSERT_FALSE(img.isNull());
    // A picture of the head, not an empty background: many distinct colours in the middle.
    QSet<QRgb> colours;
    for (int y = img.height() / 4; y < 3 * img.height() / 4; y += 3)
        for (int x = img.width() / 4; x < 3 * img.width() / 4; x += 3)
            colours.insert(img.pixel(x, y));
    EXPECT_GT(colours.size(), 200);
    EXPECT_NE(window->windowTitle().toStdString().find("STD BRAIN"), std::string::npos);
}

TEST_F(GuiTest, StudyInformationShowsWhatInfoReports) {
    openHead();
    // The menu entry behind Ctrl+I (without a window manager Xvfb gives the window no key focus).
    QAction* info = nullptr;
    for (QAction* a : window->findChildren<QAction*>())
        if (a->shortcut() == QKeySequence(Qt::CTRL | Qt::Key_I))
            info = a;
    ASSERT_TRUE(info);
    info->trigger();
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return window->findChild<StudyInfoDialog*>() != nullptr; }, 5000));
    const auto* text =
        window->findChild<StudyInfoDialog*>()->findChild<QTextBrowser*>("studyInformation");
    ASSERT_TRUE(text);
    const QString shown = text->toPlainText();
    EXPECT_TRUE(shown.contains("512 × 512 × 28")) << shown.toStdString();
    EXPECT_TRUE(shown.contains("STD BRAIN 5MM"));
    EXPECT_TRUE(shown.contains(QString::fromStdString(window->study()->volume.study.seriesUid)));
    EXPECT_TRUE(shown.contains("-1024 to 782 HU"));
}

TEST_F(GuiTest, RulerMeasuresBetweenTwoSurfacePoints) {
    openHead();
    Viewport* v = window->viewport();
    v->setRulerMode(true);
    QSignalSpy measured(v, &Viewport::rulerMeasured);
    const QPoint a(v->width() / 2 - 60, v->height() / 2),
        b(v->width() / 2 + 60, v->height() / 2 + 30);
    QTest::mouseClick(v, Qt::LeftButton, {}, a);
    QTest::mouseClick(v, Qt::LeftButton, {}, b);
    ASSERT_EQ(measured.count(), 1);
    ASSERT_EQ(v->rulerPoints().size(), 2u);
    const double mm = measured.first().at(0).toDouble();
    EXPECT_NEAR(mm, length(v->rulerPoints()[1] - v->rulerPoints()[0]), 1e-9);
    EXPECT_GT(mm, 20);
    EXPECT_FALSE(v->hotspotPinned()) << "with the ruler on, clicks do not pin the hotspot";
    // Both ends lie on the skin (-500 HU iso-surface): the CT there is close to the iso-value.
    for (const Vec3& p : v->rulerPoints()) {
        double hu = 0;
        const Volume& vol = window->study()->volume;
        ASSERT_TRUE(sampleTrilinear(vol.grid, vol.voxels, vol.grid.lpsToIndex(p), hu));
        EXPECT_NEAR(hu, -500, 150);
    }
    const QImage shot = v->grabFramebuffer();
    shot.save(QString::fromStdString(test::outputDir()) + "/gui-ruler.png");
    // The line is drawn in the ruler's yellow between the ends.
    const QPoint mid = (a + b) / 2;
    bool yellow = false;
    for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx) {
            const QColor c = shot.pixelColor(int((mid.x() + dx) * shot.devicePixelRatio()),
                                             int((mid.y() + dy) * shot.devicePixelRatio()));
            yellow = yellow || (c.red() > 200 && c.green() > 180 && c.blue() < 80);
        }
    EXPECT_TRUE(yellow);
}

TEST_F(GuiTest, LinkedSliceViews) {
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    const auto& views = window->sliceViews();
    ASSERT_EQ(views.size(), 4u);  // axial, coronal, sagittal, oblique
    SliceView* axial = views[0];
    ASSERT_FALSE(axial->image().isNull());
    EXPECT_EQ(std::string(axial->plane().edgeLetters()[0]), "R");
    // Clicking the axial view puts the 3D focus point there; the other two planes pass through it.
    const QPoint at(axial->width() / 2 + 20, axial->height() / 2 - 10);
    const Vec3 expected =
        axial->plane().lpsAt(at.x() - 0.5, at.y() - 0.5);  // the point under the cursor
    QTest::mouseClick(axial, Qt::LeftButton, {}, at);
    const render::ViewSettings s = window->viewport()->settings();
    ASSERT_TRUE(s.hasFocusPoint);
    EXPECT_LT(length(s.focusPoint - expected), axial->plane().mmPerPixel);
    EXPECT_TRUE(window->viewport()->hotspotPinned());
    // Through the point: on the slice nearest it (within half a voxel).
    const Vec3 sp = window->study()->volume.grid.spacing;
    EXPECT_NEAR(views[1]->plane().centre.y, s.focusPoint.y, sp.y / 2 + 1e-6)
        << "the coronal plane through the point";
    EXPECT_NEAR(views[2]->plane().centre.x, s.focusPoint.x, sp.x / 2 + 1e-6)
        << "the sagittal plane through the point";
    // Moving the hotspot in 3D moves the slices.
    render::ViewSettings moved = s;
    moved.focusPoint = s.focusPoint + Vec3{0, 0, 15};
    window->viewport()->setSettings(moved);
    EXPECT_NEAR(axial->plane().centre.z, moved.focusPoint.z, sp.z / 2 + 1e-6);
    // Window/level presets change the picture: bone 1800/400 darkens soft tissue.
    auto* wl = window->findChild<QComboBox*>("windowLevel");
    ASSERT_TRUE(wl);
    const QImage soft = axial->image();
    wl->setCurrentIndex(1);
    EXPECT_EQ(axial->window(), 1800);
    EXPECT_EQ(views[2]->level(), 400);
    EXPECT_NE(soft, axial->image());
    // The label map shows as a translucent overlay: some pixels carry a segment's tint.
    int tinted = 0;
    for (int y = 0; y < soft.height(); y += 4)
        for (int x = 0; x < soft.width(); x += 4) {
            const QColor c = soft.pixelColor(x, y);
            tinted += std::abs(c.red() - c.green()) > 20 || std::abs(c.green() - c.blue()) > 20;
        }
    EXPECT_GT(tinted, 50);
}

TEST_F(GuiTest, RecentStudiesAndTheHelpTable) {
    // The config folder is the tests' own (main() below); earlier tests of this process may
    // have filled the list: it starts empty here.
    QFile::remove(QStandardPaths::writableLocation(QStandardPaths::GenericConfigLocation) +
                  "/ClearView/recent-studies.json");
    ASSERT_TRUE(window->recentStudies().empty());
    openHead();
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    std::vector<StudyRequest> recent = window->recentStudies();
    ASSERT_EQ(recent.size(), 2u);
    EXPECT_EQ(recent[0].sample, "abdomen") << "newest first";
    EXPECT_EQ(recent[1], StudyRequest{});
    // Kept across windows (runs), and File > Open Recent opens an entry.
    MainWindow other;
    EXPECT_EQ(other.recentStudies().size(), 2u);
    QMenu* menu = nullptr;
    for (QMenu* m : window->findChildren<QMenu*>())
        if (m->title() == "Open &Recent")
            menu = m;
    ASSERT_TRUE(menu);
    emit menu->aboutToShow();
    QStringList texts;
    for (QAction* a : menu->actions())
        texts << a->text();
    ASSERT_GE(texts.size(), 2) << texts.join(" | ").toStdString();
    EXPECT_EQ(texts[0], "&1 Sample: abdomen") << texts.join(" | ").toStdString();
    EXPECT_EQ(texts[1], "&2 Sample: head");
    loaded.clear();
    menu->actions()[1]->trigger();
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_FALSE(window->study()->labels) << "the head again, without the abdomen's labels";
    EXPECT_EQ(window->recentStudies()[0], StudyRequest{}) << "it moves to the top, once";
    EXPECT_EQ(window->recentStudies().size(), 2u);

    // Menu texts show a literal & where the name has one ("Skin & Bone", not "Skin _Bone").
    bool skinBone = false;
    for (QAction* a : window->findChildren<QAction*>())
        skinBone |= a->text() == "Skin && Bone";
    EXPECT_TRUE(skinBone);

    // Help > Keyboard and Mouse (F1) lists every shortcut of the menus and the mouse gestures.
    QAction* help = nullptr;
    for (QAction* a : window->findChildren<QAction*>())
        if (a->shortcut() == QKeySequence(QKeySequence::HelpContents))
            help = a;
    ASSERT_TRUE(help);
    QStringList rows;
    QTimer::singleShot(0, window.get(), [&] {
        auto* table = window->findChild<QTableWidget*>("shortcutTable");
        if (table) {
            for (int r = 0; r < table->rowCount(); ++r)
                rows << table->item(r, 0)->text() + " = " + table->item(r, 1)->text();
            table->window()->close();
        }
    });
    help->trigger();  // modal until the timer closes it
    const QString all = rows.join("\n");
    for (const char* row :
         {"Ctrl+O = File > Open DICOM Folder...", "Space = View > Pin the Hotspot",
          "1 = View > Slice Window/Level > ", "Ctrl+wheel = the hotspot's radius",
          "F1 = Help > Keyboard and Mouse..."})
        EXPECT_TRUE(all.contains(row)) << row << " in\n" << all.toStdString();
}

TEST_F(GuiTest, TheWindowLevelBoxFollowsARightDrag) {
    openHead();
    auto* box = window->findChild<QComboBox*>("windowLevel");
    ASSERT_TRUE(box);
    SliceView* axial = window->sliceViews().front();
    const QString preset = box->currentText();
    drag(axial, Qt::RightButton, {40, 40}, {25, -10});
    EXPECT_EQ(
        box->currentText(),
        QString("Custom  %1/%2").arg(axial->window(), 0, 'f', 0).arg(axial->level(), 0, 'f', 0))
        << "was " << preset.toStdString();
    EXPECT_NE(box->currentText(), preset);
    // Choosing a preset again sets it, and the box shows its name.
    box->setCurrentIndex(1);
    EXPECT_EQ(axial->window(), windowLevelPresets()[1].window);
    EXPECT_TRUE(box->currentText().startsWith(windowLevelPresets()[1].name));
}

TEST_F(GuiTest, OpeningTheShownStudyAgainKeepsTheView) {
    // The series browser on the folder of the study shown (one series: it opens at once) reads
    // the study again; the radius, the view and the layers the user set stay.
    openHead();
    render::ViewSettings s = window->viewport()->settings();
    s.radiusMm = 23;
    s.camera.azimuthDeg = 40;
    s.layers.pop_back();
    window->viewport()->setSettings(s);
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->browseFolder(QString::fromStdString(window->study()->volume.study.sourcePath));
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_EQ(window->viewport()->settings().radiusMm, 23);
    EXPECT_EQ(window->viewport()->settings().camera.azimuthDeg, 40);
    EXPECT_EQ(window->viewport()->settings().layers.size(), s.layers.size());
    EXPECT_TRUE(window->statusBar()->currentMessage().startsWith("Opened again"));
    // Another study starts from its own defaults.
    loaded.clear();
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_NE(window->viewport()->settings().radiusMm, 23);
    EXPECT_EQ(window->viewport()->settings().camera.azimuthDeg, 0);
}

TEST_F(GuiTest, ExportSegmentSurfaceSaysThereIsNoneBeforeAskingForAFile) {
    openHead();  // no label map: nothing to export
    QAction* exportStl = nullptr;
    for (QAction* a : window->findChildren<QAction*>())
        if (a->text().startsWith("Export Segment Sur&face"))
            exportStl = a;
    ASSERT_TRUE(exportStl);
    bool askedForAFile = false;
    QTimer closer;  // a file dialog, should one open, is closed so that the test goes on
    QObject::connect(&closer, &QTimer::timeout, [&] {
        if (QWidget* modal = QApplication::activeModalWidget())
            if (auto* dialog = qobject_cast<QDialog*>(modal);
                dialog && modal->inherits("QFileDialog")) {
                askedForAFile = true;
                dialog->reject();
            }
    });
    closer.start(100);
    exportStl->trigger();
    closer.stop();
    EXPECT_FALSE(askedForAFile);
    EXPECT_TRUE(window->lastError().contains("no segment layer to export"))
        << window->lastError().toStdString();
}

TEST_F(GuiTest, TheStatusBarKeepsItsFieldsApart) {
    openHead();
    auto* cursor = window->findChild<StatusField*>("cursorReadout");
    auto* proximity = window->findChild<StatusField*>("hotspotProximity");
    ASSERT_TRUE(cursor && proximity);
    const QString longText =
        QString("under the cursor: ") + QString("skin -500 HU at L 12.3 ").repeated(20);
    // Set directly, the viewport quiet: it clears its readouts whenever the view changes, and
    // the first frames still settle it.
    const QSignalBlocker quiet(window->viewport());
    cursor->setFullText(longText);
    proximity->setFullText("closest in hotspot: bone 4.2 mm");
    window->statusBar()->showMessage("Saved /tmp/a-report-image-with-a-long-name.png", 5000);
    QTest::qWait(50);
    // A message does not hide or cover the readouts; the fields lie side by side within the bar.
    auto* message = window->findChild<StatusField*>("statusMessage");
    ASSERT_TRUE(message);
    EXPECT_EQ(message->text(), "Saved /tmp/a-report-image-with-a-long-name.png");
    EXPECT_FALSE(message->geometry().intersects(cursor->geometry()));
    EXPECT_GE(message->width(), 200);
    EXPECT_TRUE(cursor->isVisible());
    EXPECT_TRUE(proximity->isVisible());
    EXPECT_FALSE(cursor->geometry().intersects(proximity->geometry()));
    EXPECT_LE(cursor->geometry().right(), window->statusBar()->width());
    EXPECT_LE(proximity->geometry().right(), window->statusBar()->width());
    EXPECT_GE(cursor->width(), 160);
    // Too long for its field: drawn cut, the whole text kept and shown as the tooltip.
    EXPECT_TRUE(cursor->isElided());
    EXPECT_EQ(cursor->text(), longText);
    EXPECT_EQ(cursor->toolTip(), longText);
    EXPECT_FALSE(proximity->isElided());
    EXPECT_TRUE(proximity->toolTip().isEmpty());
    window->statusBar()->clearMessage();
    EXPECT_TRUE(message->text().isEmpty()) << "a message gone leaves its field empty";
}

TEST_F(GuiTest, KeyboardShortcutsForEverythingFrequent) {
    openHead();
    std::map<QString, QAction*> byKey;
    for (QAction* a : window->findChildren<QAction*>()) {
        if (a->shortcut().isEmpty())
            continue;
        const QString key = a->shortcut().toString();
        EXPECT_EQ(byKey.count(key), 0u) << "two actions share " << key.toStdString();
        byKey[key] = a;
    }
    for (const char* key : {"Ctrl+O",
                            "Ctrl+B",
                            "Ctrl+I",
                            "Ctrl+S",
                            "Ctrl+E",
                            "Ctrl+Shift+O",
                            "Ctrl+Shift+S",
                            "A",
                            "P",
                            "L",
                            "R",
                            "S",
                            "I",
                            "Home",
                            "Ctrl++",
                            "Ctrl+-",
                            "M",
                            "Space",
                            "1",
                            "2",
                            "3",
                            "4",
                            "D",
                            "Ctrl+Q"})
        EXPECT_EQ(byKey.count(key), 1u) << "no action for " << key;
    // A few of them do what they say.
    byKey["L"]->trigger();
    EXPECT_EQ(window->viewport()->settings().camera.view, render::ViewDirection::Left);
    byKey["Home"]->trigger();
    EXPECT_EQ(window->viewport()->settings().camera.view, render::ViewDirection::Anterior);
    const bool pinned = window->viewport()->hotspotPinned();
    byKey["Space"]->trigger();
    EXPECT_NE(window->viewport()->hotspotPinned(), pinned);
    byKey["2"]->trigger();
    EXPECT_EQ(window->sliceViews()[0]->window(), 1800);
}

TEST_F(GuiTest, LayerVisibilityAndTheHistogramSlider) {
    openHead();
    auto* list = window->layersPanel()->findChild<QListWidget*>();
    ASSERT_TRUE(list);
    ASSERT_EQ(list->count(), 2);
    EXPECT_EQ(list->item(0)->checkState(), Qt::Checked);
    const QImage both = window->viewport()->grabFramebuffer();
    // Hiding the skin: the layer stays in the list and the settings, the frame shows bone only.
    list->item(0)->setCheckState(Qt::Unchecked);
    EXPECT_EQ(window->viewport()->settings().layers.size(), 2u);
    EXPECT_FALSE(window->viewport()->settings().layers[0].visible);
    const QImage boneOnly = window->viewport()->grabFramebuffer();
    EXPECT_NE(both, boneOnly);
    list->item(0)->setCheckState(Qt::Checked);
    EXPECT_TRUE(window->viewport()->settings().layers[0].visible);
    // The histogram slider under the iso-value: a click sets the selected iso layer's HU there.
    list->setCurrentRow(1);  // bone, iso 300 HU
    auto* histogram = window->layersPanel()->findChild<HistogramSlider*>("isoHistogram");
    ASSERT_TRUE(histogram);
    EXPECT_LE(histogram->minimum(), -1000);
    const double x = histogram->xOf(500);
    QTest::mouseClick(histogram, Qt::LeftButton, {},
                      QPoint(int(std::lround(x)), histogram->height() / 2));
    const double iso = window->viewport()->settings().layers[1].isoHu;
    EXPECT_NEAR(iso, 500, (histogram->maximum() - histogram->minimum()) / histogram->width() + 1);
    EXPECT_NEAR(window->layersPanel()->findChild<QDoubleSpinBox*>("isoValue")->value(), iso, 1e-9);
}

TEST_F(GuiTest, PanLettersAndToolbar) {
    openHead();
    Viewport* v = window->viewport();
    // The orientation letters over the 3D view: an R (yellow) at the left edge of the anterior
    // view.
    const QImage shot = v->grabFramebuffer();
    int yellow = 0;
    for (int y = shot.height() / 2 - 12; y < shot.height() / 2 + 12; ++y)
        for (int x = 0; x < 24; ++x) {
            const QColor c = shot.pixelColor(x, y);
            yellow += c.red() > 200 && c.green() > 180 && c.blue() < 80;
        }
    EXPECT_GT(yellow, 5);
    // Middle-drag pans: the orbit centre follows the mouse; Home resets it.
    const QPoint c(v->width() / 2, v->height() / 2);
    drag(v, Qt::MiddleButton, c, QPoint(40, 0));
    EXPECT_LT(v->settings().camera.panRightMm, -5)
        << "dragging right moves the view centre to the left";
    const QImage panned = v->grabFramebuffer();
    EXPECT_NE(panned, shot);
    QAction* home = nullptr;
    for (QAction* a : window->findChildren<QAction*>())
        if (a->shortcut() == QKeySequence(Qt::Key_Home))
            home = a;
    ASSERT_TRUE(home);
    home->trigger();
    EXPECT_EQ(v->settings().camera.panRightMm, 0);
    auto* bar = window->findChild<QToolBar*>("mainToolBar");
    ASSERT_TRUE(bar);
    EXPECT_GE(bar->actions().size(), 7);
}

TEST_F(GuiTest, HotspotFollowsTheMouseWithCompositingOnly) {
    openHead();
    Viewport* v = window->viewport();
    const QPoint centre(v->width() / 2, v->height() / 2);
    QTest::mouseMove(v, centre);
    ASSERT_TRUE(QTest::qWaitFor([&] { return v->settings().hasFocusPoint; }, kWaitMs));
    const Vec3 first = v->settings().focusPoint;
    const QImage before = v->grabFramebuffer();
    const render::PassCounts counts = v->passCounts();
    QTest::mouseMove(v, centre + QPoint(40, -30));
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return length(v->settings().focusPoint - first) > 1; }, kWaitMs));
    const QImage after = v->grabFramebuffer();
    EXPECT_NE(before, after);
    EXPECT_EQ(v->passCounts().extraction, counts.extraction)
        << "moving the hotspot must not re-extract";
    EXPECT_GT(v->passCounts().composite, counts.composite);
}

// The window system gives the mouse over the 3D view to its GL window (app/gui/ViewSurface.h),
// not to the viewport widget the other tests send it to: that window hands each event on. A move
// places the hotspot, a click pins it and focuses the viewport (never the GL window), a drag
// rotates, the wheel zooms.
TEST_F(GuiTest, TheViewsGlWindowHandsTheMouseToTheViewport) {
    openHead();
    Viewport* v = window->viewport();
    QWindow* gl = v->surface();
    ASSERT_TRUE(gl->isExposed());
    const QPoint c(v->width() / 2, v->height() / 2);
    QTest::mouseMove(gl, c);
    ASSERT_TRUE(QTest::qWaitFor([&] { return v->settings().hasFocusPoint; }, kWaitMs));
    const Vec3 first = v->settings().focusPoint;
    QTest::mouseMove(gl, c + QPoint(40, -30));
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return length(v->settings().focusPoint - first) > 1; }, kWaitMs));

    const bool pinned = v->hotspotPinned();
    QTest::mouseClick(gl, Qt::LeftButton, Qt::NoModifier, c);
    EXPECT_NE(v->hotspotPinned(), pinned);
    EXPECT_EQ(window->focusWidget(), v);
    EXPECT_TRUE(gl->flags() & Qt::WindowDoesNotAcceptFocus);

    // Only the rotation is asserted: whether the camera still counts as moving at the release
    // depends on how long the frames in between took (Viewport::kSettleMs).
    const double azimuth = v->settings().camera.azimuthDeg;
    const bool pinnedBeforeDrag = v->hotspotPinned();
    QTest::mousePress(gl, Qt::LeftButton, Qt::NoModifier, c);
    QTest::mouseMove(gl, c + QPoint(30, 0));
    QTest::mouseMove(gl, c + QPoint(60, 0));
    QTest::mouseRelease(gl, Qt::LeftButton, Qt::NoModifier, c + QPoint(60, 0));
    EXPECT_NE(v->settings().camera.azimuthDeg, azimuth);
    EXPECT_EQ(v->hotspotPinned(), pinnedBeforeDrag) << "a drag is no click";

    const double zoom = v->settings().camera.zoom;
    const QPointF at(c);
    QWheelEvent wheel(at, gl->mapToGlobal(at), {}, {0, 120}, Qt::NoButton, Qt::NoModifier,
                      Qt::NoScrollPhase, false);
    QApplication::sendEvent(gl, &wheel);
    EXPECT_GT(v->settings().camera.zoom, zoom);
}

TEST_F(GuiTest, DragRotatesAndReextracts) {
    openHead();
    Viewport* v = window->viewport();
    const int extractions = v->passCounts().extraction;
    // The first move of a study is planned from its settled full frame (its own cost not
    // measured yet): whatever that gave, not the fixed first guess (app/common/MovingResolution.h).
    const double planned = v->movingScale();
    EXPECT_NE(planned, MovingResolution::kFirstScale) << "planned from the settled frame";
    const QPoint c(v->width() / 2, v->height() / 2);
    drag(v, Qt::LeftButton, c, QPoint(60, 0));
    EXPECT_NE(v->settings().camera.azimuthDeg, 0);
    EXPECT_TRUE(v->isMovingCamera());
    v->grabFramebuffer();
    EXPECT_GT(v->passCounts().extraction, extractions);
    // Progressive: the move's first frame at the planned scale, full resolution as soon as the
    // button is released.
    const QSize full(int(v->width() * v->devicePixelRatioF()),
                     int(v->height() * v->devicePixelRatioF()));
    EXPECT_EQ(v->lastRenderSize(), QSize(int(v->width() * v->devicePixelRatioF() * planned),
                                         int(v->height() * v->devicePixelRatioF() * planned)));
    EXPECT_GT(v->lastFrameMs(), 0);
    // The next frame's scale follows from the one measured: within its bounds, and smaller where
    // this frame missed the time planned for it (less still once the window's copy is measured).
    EXPECT_GE(v->movingScale(), MovingResolution::kMinScale);
    EXPECT_LE(v->movingScale(), 1.0);
    if (v->lastFrameMs() > MovingResolution::kPlannedShare * 1000.0 / v->targetFps()) {
        EXPECT_LT(v->movingScale(), planned);
    }
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isMovingCamera(); }, 500))
        << "the full-resolution frame follows the release within half a second";
    v->grabFramebuffer();
    EXPECT_EQ(v->lastRenderSize(), full);
}

TEST_F(GuiTest, TickingASegmentAddsItAsFocus) {
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    auto* list = window->findChild<SegmentList*>("segmentList");
    ASSERT_NE(list, nullptr);
    QModelIndex liver;
    for (int i = 0; i < list->model()->rowCount(); ++i)
        if (list->model()->index(i, SegmentTableModel::Name).data().toString() == "liver")
            liver = list->model()->index(i, SegmentTableModel::Shown);
    ASSERT_TRUE(liver.isValid());
    // Open the skin with a wide hotspot, so that what lies inside shows.
    window->viewport()->setSettings(
        wideOpenHotspot(window->viewport()->settings(), window->study()->volume));
    const QImage before = window->viewport()->grabFramebuffer();
    list->model()->setData(liver, Qt::Checked, Qt::CheckStateRole);
    // The liver's surface is prepared on a worker thread; the window stays interactive meanwhile.
    EXPECT_TRUE(window->viewport()->isPreparingSegments());
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return !window->viewport()->isPreparingSegments(); }, kWaitMs));
    const auto& layers = window->viewport()->settings().layers;
    ASSERT_EQ(layers.size(), 3u);
    EXPECT_EQ(layers.back().source, render::LayerSource::Segment);
    EXPECT_EQ(layers.back().role, render::LayerRole::Focus);
    EXPECT_EQ(layers.back().name, "liver");
    const QImage after = window->viewport()->grabFramebuffer();
    EXPECT_NE(before, after);
    // Over the skin the status bar reads the exact distance to the liver (its distance field).
    window->viewport()->setHotspotPinned(true);
    QSignalSpy cursor(window->viewport(), &Viewport::cursorInfo);
    bool nearest = false;
    for (int y = 2; y <= 6 && !nearest; ++y)
        for (int x = 2; x <= 6 && !nearest; ++x) {
            QTest::mouseMove(window->viewport(), QPoint(window->viewport()->width() * x / 8,
                                                        window->viewport()->height() * y / 8));
            QTest::qWait(30);
            for (const auto& args : cursor)
                nearest = nearest || args.at(0).toString().contains(
                                         QRegularExpression("nearest liver [0-9.]+ mm"));
        }
    EXPECT_TRUE(nearest) << (cursor.isEmpty() ? std::string("no cursor text")
                                              : cursor.last().at(0).toString().toStdString());
    // Once the hotspot rests, the status bar gives the closest approach inside it, worked out on a
    // worker thread.
    auto* proximity = window->findChild<QLabel*>("hotspotProximity");
    ASSERT_TRUE(proximity);
    EXPECT_TRUE(QTest::qWaitFor(
        [&] {
            return proximity->text().contains(
                QRegularExpression("closest in hotspot: liver [0-9.]+ mm"));
        },
        20000))
        << proximity->text().toStdString();
    EXPECT_TRUE(window->lastError().isEmpty()) << window->lastError().toStdString();
    const QString stl = QString::fromStdString(test::outputDir()) + "/gui-liver.stl";
    QFile::remove(stl);
    EXPECT_TRUE(window->exportSurface(stl)) << window->lastError().toStdString();
    EXPECT_TRUE(window->isExportingSurface()) << "the surface is written on a worker thread";
    EXPECT_TRUE(QTest::qWaitFor([&] { return !window->isExportingSurface(); }, 30000));
    QTest::qWait(50);  // the finished signal reaches the window
    EXPECT_TRUE(window->statusBar()->currentMessage().contains("triangles"))
        << window->statusBar()->currentMessage().toStdString();
    EXPECT_GT(QFile(stl).size(), 10000);
    // The readouts belong to the view they were made from: with the liver gone, so are they.
    auto* cursorField = window->findChild<StatusField*>("cursorReadout");
    ASSERT_TRUE(cursorField);
    EXPECT_FALSE(cursorField->text().isEmpty());
    list->model()->setData(liver, Qt::Unchecked, Qt::CheckStateRole);
    EXPECT_EQ(window->viewport()->settings().layers.size(), 2u);
    EXPECT_TRUE(cursorField->text().isEmpty()) << cursorField->text().toStdString();
    EXPECT_TRUE(QTest::qWaitFor([&] { return !proximity->text().contains("liver"); }, 20000))
        << proximity->text().toStdString();
    // And another study takes every readout of this one away.
    proximity->setText("closest in hotspot: liver 1.0 mm");
    loaded.clear();
    window->openStudy(StudyRequest{});
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_FALSE(proximity->text().contains("liver")) << proximity->text().toStdString();
}

// The Cropping panel: ticking Crop and moving the anterior limit 40 mm inward crops the view.
TEST_F(GuiTest, CropPanelCropsTheAnteriorOfTheHead) {
    openHead();
    CropPanel* panel = window->cropPanel();
    ASSERT_TRUE(panel);
    ASSERT_TRUE(panel->isEnabled());
    auto* crop = panel->findChild<QCheckBox*>("cropEnabled");
    auto* yMin = panel->findChild<QDoubleSpinBox*>("cropYMin");
    ASSERT_TRUE(crop && yMin);
    // The limits start at the whole volume: the extent of the grid's corners.
    const Grid& grid = window->study()->volume.grid;
    double lo = 1e300, hi = -1e300;
    for (const Vec3& c : grid.cornersLps()) {
        lo = std::min(lo, c.y);
        hi = std::max(hi, c.y);
    }
    EXPECT_NEAR(yMin->value(), lo, 0.051);
    EXPECT_NEAR(panel->findChild<QDoubleSpinBox*>("cropYMax")->value(), hi, 0.051);
    EXPECT_FALSE(window->viewport()->settings().cropLps);
    const QImage before = window->viewport()->grabFramebuffer();
    crop->setChecked(true);
    ASSERT_TRUE(window->viewport()->settings().cropLps);
    yMin->setValue(yMin->value() + 40);
    const auto box = window->viewport()->settings().cropLps;
    ASSERT_TRUE(box);
    EXPECT_NEAR(box->min.y, lo + 40, 0.051);
    EXPECT_NEAR(box->max.y, hi, 0.051);
    const QImage after = window->viewport()->grabFramebuffer();
    EXPECT_NE(before, after) << "the face is cut away";
    // Unticking restores the whole head; a loaded view with a crop shows its limits.
    crop->setChecked(false);
    EXPECT_FALSE(window->viewport()->settings().cropLps);
    render::ViewSettings s = window->viewport()->settings();
    s.cropLps = render::CropBox{{grid.centerLps().x - 30, lo, grid.centerLps().z - 20},
                                {grid.centerLps().x + 30, hi, grid.centerLps().z + 20}};
    window->viewport()->setSettings(s);
    EXPECT_TRUE(crop->isChecked());
    EXPECT_NEAR(panel->findChild<QDoubleSpinBox*>("cropXMax")->value(), grid.centerLps().x + 30,
                0.051);
    EXPECT_EQ(window->viewport()->settings().cropLps, s.cropLps)
        << "showing a crop does not change it";
}

// Cut in front of the hotspot, and a clip plane through the hotspot facing the view.
TEST_F(GuiTest, CropPanelCutsInFrontOfTheHotspotAndAddsClipPlanes) {
    openHead();
    Viewport* v = window->viewport();
    v->setHotspotPinned(true);
    render::ViewSettings s = v->settings();
    s.hasFocusPoint = true;
    s.focusPoint = window->study()->volume.grid.centerLps();
    v->setSettings(s);
    CropPanel* panel = window->cropPanel();
    auto* atHotspot = panel->findChild<QCheckBox*>("clipAtHotspot");
    ASSERT_TRUE(atHotspot);
    const QImage before = v->grabFramebuffer();
    atHotspot->setChecked(true);
    EXPECT_TRUE(v->settings().clipAtHotspot);
    const QImage cut = v->grabFramebuffer();
    EXPECT_NE(before, cut) << "what lies in front of the focus point is cut away";
    atHotspot->setChecked(false);
    EXPECT_FALSE(v->settings().clipAtHotspot);
    EXPECT_EQ(v->grabFramebuffer(), before);

    auto* add = panel->findChild<QPushButton*>("addClipPlane");
    auto* remove = panel->findChild<QPushButton*>("removeClipPlane");
    auto* list = panel->findChild<QListWidget*>("clipPlaneList");
    ASSERT_TRUE(add && remove && list);
    ASSERT_TRUE(add->isEnabled());
    EXPECT_FALSE(remove->isEnabled());
    add->click();
    ASSERT_EQ(v->settings().clipPlanes.size(), 1u);
    const render::ClipPlane plane = v->settings().clipPlanes.front();
    EXPECT_EQ(plane.point, s.focusPoint);
    const Vec3 forward =
        render::makeCamera(s.camera, window->study()->volume.grid, v->width(), v->height()).forward;
    EXPECT_NEAR(length(plane.normal - forward), 0, 1e-9);
    ASSERT_EQ(list->count(), 1);
    EXPECT_TRUE(list->item(0)->text().contains("anterior")) << list->item(0)->text().toStdString();
    EXPECT_NE(v->grabFramebuffer(), before);
    for (int i = 1; i < render::ViewSettings::kMaxClipPlanes; ++i)
        add->click();
    EXPECT_EQ(int(v->settings().clipPlanes.size()), render::ViewSettings::kMaxClipPlanes);
    EXPECT_FALSE(add->isEnabled()) << "no more planes than the shaders hold";
    while (remove->isEnabled())
        remove->click();
    EXPECT_TRUE(v->settings().clipPlanes.empty());
    EXPECT_EQ(list->count(), 0);
}

// Remove table reloads the study with the table removed, keeps the view and says what it took.
TEST_F(GuiTest, CropPanelRemoveTableReloadsTheStudyKeepingTheView) {
    openHead();
    render::ViewSettings s = window->viewport()->settings();
    s.radiusMm = 77;
    s.camera.view = render::ViewDirection::Left;
    window->viewport()->setSettings(s);
    auto* table = window->cropPanel()->findChild<QCheckBox*>("removeTable");
    ASSERT_TRUE(table);
    EXPECT_FALSE(window->study()->tableRemoval);
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    table->setChecked(true);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    ASSERT_TRUE(window->study()->tableRemoval);
    EXPECT_EQ(window->viewport()->settings().radiusMm, 77);
    EXPECT_EQ(window->viewport()->settings().camera.view, render::ViewDirection::Left);
    EXPECT_TRUE(window->statusBar()->currentMessage().contains("table removal:"))
        << window->statusBar()->currentMessage().toStdString();
    EXPECT_TRUE(table->isChecked());
    table->setChecked(false);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 1; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_FALSE(window->study()->tableRemoval);
    EXPECT_EQ(window->viewport()->settings().radiusMm, 77);
}

// Closest approach (View menu, C): the hotspot pinned where the liver comes closest to the skin,
// both points joined by a line with the distance; then kidney to liver; a bad name shows a dialog.
TEST_F(GuiTest, ClosestApproachPinsTheHotspotAndDrawsTheDistance) {
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    QAction* action = nullptr;
    for (QAction* a : window->findChildren<QAction*>())
        if (a->shortcut() == QKeySequence(Qt::Key_C))
            action = a;
    ASSERT_NE(action, nullptr);
    EXPECT_TRUE(action->text().contains("Closest")) << action->text().toStdString();
    Viewport* v = window->viewport();
    ASSERT_TRUE(window->showClosestApproach({"liver"}));
    ASSERT_TRUE(QTest::qWaitFor([&] { return v->closestApproach().has_value(); }, 30000))
        << window->lastError().toStdString();
    const ClosestApproach c = *v->closestApproach();
    EXPECT_EQ(c.nameA, "liver");
    EXPECT_GT(c.distanceMm, 3.0);
    EXPECT_TRUE(v->hotspotPinned());
    EXPECT_EQ(v->settings().focusPoint, c.hotspotLps);
    EXPECT_EQ(c.hotspotLps, c.lpsB) << "on the skin";
    EXPECT_TRUE(window->statusBar()->currentMessage().contains(
        QRegularExpression("Closest approach: liver to iso:-500 [0-9.]+ mm")))
        << window->statusBar()->currentMessage().toStdString();
    // The line between the two points, in cyan, through the projection of their midpoint.
    const QImage shot = v->grabFramebuffer();
    shot.save(QString::fromStdString(test::outputDir()) + "/gui-closest.png");
    const render::CameraFrame cam = render::makeCamera(
        v->settings().camera, window->study()->volume.grid, shot.width(), shot.height());
    const auto mid = cam.project((c.lpsA + c.lpsB) * 0.5, shot.width(), shot.height());
    ASSERT_TRUE(mid);
    bool cyan = false;
    for (int dy = -4; dy <= 4; ++dy)
        for (int dx = -4; dx <= 4; ++dx) {
            const int x = int((*mid)[0]) + dx, y = int((*mid)[1]) + dy;
            if (x < 0 || y < 0 || x >= shot.width() || y >= shot.height())
                continue;
            const QColor p = shot.pixelColor(x, y);
            cyan = cyan || (p.red() < 90 && p.green() > 170 && p.blue() > 200);
        }
    EXPECT_TRUE(cyan);
    // Two segments: the hotspot midway between them.
    ASSERT_TRUE(window->showClosestApproach({"kidney_right", "liver"}));
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return v->closestApproach() && v->closestApproach()->nameA == "kidney_right"; },
        30000))
        << window->lastError().toStdString();
    const ClosestApproach k = *v->closestApproach();
    EXPECT_EQ(k.nameB, "liver");
    EXPECT_LT(length(v->settings().focusPoint - (k.lpsA + k.lpsB) * 0.5), 1e-9);
    ASSERT_TRUE(window->showClosestApproach({"unicorn"}));
    EXPECT_TRUE(QTest::qWaitFor([&] { return window->lastError().contains("unicorn"); }, 30000))
        << window->lastError().toStdString();
    EXPECT_EQ(v->settings().focusPoint, k.hotspotLps) << "the hotspot stays where it was";
}

TEST_F(GuiTest, SessionRoundTripRestoresTheView) {
    openHead();
    Viewport* v = window->viewport();
    render::ViewSettings s = v->settings();
    s.camera.azimuthDeg = 35;
    s.radiusMm = 31;
    s.hasFocusPoint = true;
    s.focusPoint = window->study()->volume.grid.centerLps();
    s.layers[0].shader = render::SurfaceShader::Gooch;
    v->setSettings(s);
    for (SliceView* slice : window->sliceViews())
        slice->setWindowLevel(1800, 400);  // bone
    const QImage before = v->grabFramebuffer();
    const QString path = QString::fromStdString(test::outputDir()) + "/gui-session.json";
    ASSERT_TRUE(window->saveSession(path)) << window->lastError().toStdString();

    MainWindow other;
    other.resize(window->size());
    other.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&other));
    other.viewport()->resize(v->size());
    QSignalSpy loaded(&other, &MainWindow::studyLoaded);
    other.openSession(path);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << other.lastError().toStdString();
    EXPECT_EQ(other.viewport()->settings().camera.azimuthDeg, 35);
    EXPECT_EQ(other.viewport()->settings().radiusMm, 31);
    EXPECT_EQ(render::invalidatedStages(other.viewport()->settings(), s), render::kStageNone);
    ASSERT_TRUE(QTest::qWaitFor([&] { return other.viewport()->hasRenderedVolume(); }, kWaitMs));
    ASSERT_EQ(other.viewport()->size(), v->size());
    EXPECT_EQ(other.viewport()->grabFramebuffer(), before) << "the same pixels";
    EXPECT_EQ(other.sliceViews()[0]->window(), 1800) << "the 2D views' window/level";
    EXPECT_EQ(other.sliceViews()[2]->level(), 400);
    EXPECT_NEAR(other.sliceViews()[0]->plane().centre.z, s.focusPoint.z,
                window->study()->volume.grid.spacing.z / 2 + 1e-6)
        << "the slices through the hotspot (on the slice nearest it)";
    // The session the view came from is an input: no export replaces it, even when told to.
    auto contents = [&] {
        std::ifstream f(path.toStdString(), std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), {});
    };
    const std::string kept = contents();
    EXPECT_FALSE(other.exportImage(path, 200, 150, false));
    EXPECT_FALSE(other.saveSession(path));
    EXPECT_NE(other.lastError().indexOf("session"), -1) << other.lastError().toStdString();
    EXPECT_EQ(contents(), kept) << "the session file is untouched";
    for (QMessageBox* box : other.findChildren<QMessageBox*>())
        box->close();
}

TEST_F(GuiTest, ExportsAnImageLargerThanTheWindow) {
    openHead();
    const QString path = QString::fromStdString(test::outputDir()) + "/gui-export.png";
    QFile::remove(path);
    ASSERT_TRUE(window->exportImage(path, 1600, 1200, true)) << window->lastError().toStdString();
    const render::RgbaImage img = app::readPng(path.toStdString());
    EXPECT_EQ(img.width, 1600);
    EXPECT_EQ(img.height, 1200);
    EXPECT_EQ(img.at(0, 0)[3], 0) << "transparent background";
    EXPECT_EQ(img.at(800, 600)[3], 255);
    // The window keeps its own size and frames afterwards.
    EXPECT_TRUE(window->viewport()->hasRenderedVolume());
    // With annotations: opaque white letters at the edges of the transparent background.
    const QString annotated =
        QString::fromStdString(test::outputDir()) + "/gui-export-annotated.png";
    QFile::remove(annotated);
    ASSERT_TRUE(window->exportImage(annotated, 1600, 1200, true, {true, true, false}));
    const render::RgbaImage a = app::readPng(annotated.toStdString());
    int white = 0;
    for (int y = 560; y < 640; ++y)
        for (int x = 0; x < 60; ++x)
            white += a.at(x, y)[0] == 255 && a.at(x, y)[3] == 255;
    EXPECT_GT(white, 20) << "the R at the left edge";
}

TEST_F(GuiTest, ExportsASecondaryCaptureIntoTheStudy) {
    openHead();
    const QString path = QString::fromStdString(test::outputDir()) + "/gui-sc.dcm";
    QFile::remove(path);
    ASSERT_TRUE(window->exportSecondaryCapture(path)) << window->lastError().toStdString();
    EXPECT_GT(QFile(path).size(), 100000);
    // Never into the DICOM input folder.
    const QString inside =
        QString::fromStdString(window->study()->inputFolders.front()) + "/sc.dcm";
    EXPECT_FALSE(window->exportSecondaryCapture(inside));
    EXPECT_FALSE(QFile::exists(inside));
    if (test::haveDciodvfy()) {
        const test::DciodvfyReport report = test::dciodvfy(path.toStdString());
        EXPECT_TRUE(report.errors.empty()) << report.text;
    }
}

TEST_F(GuiTest, ClickPinsTheHotspot) {
    openHead();
    Viewport* v = window->viewport();
    const QPoint c(v->width() / 2, v->height() / 2);
    QTest::mouseMove(v, c);
    ASSERT_TRUE(QTest::qWaitFor([&] { return v->settings().hasFocusPoint; }, kWaitMs));
    QTest::mouseClick(v, Qt::LeftButton, Qt::NoModifier, c);
    EXPECT_TRUE(v->hotspotPinned());
    const Vec3 pinned = v->settings().focusPoint;
    QTest::mouseMove(v, c + QPoint(50, 20));
    QTest::qWait(50);
    EXPECT_EQ(length(v->settings().focusPoint - pinned), 0) << "a pinned hotspot stays";
    QTest::mouseClick(v, Qt::LeftButton, Qt::NoModifier, c + QPoint(50, 20));
    EXPECT_FALSE(v->hotspotPinned());
    QTest::mouseMove(v, c + QPoint(-40, 10));
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return length(v->settings().focusPoint - pinned) > 1; }, kWaitMs));
}

TEST_F(GuiTest, PresetsFromDataFiles) {
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs));
    auto focusNames = [&] {
        std::vector<std::string> names;
        for (const auto& l : window->viewport()->settings().layers)
            if (l.source == render::LayerSource::Segment)
                names.push_back(l.name);
        return names;
    };
    ASSERT_TRUE(window->applyPreset("organs")) << window->lastError().toStdString();
    const auto organs = focusNames();
    EXPECT_NE(std::find(organs.begin(), organs.end(), "liver"), organs.end());
    EXPECT_NE(std::find(organs.begin(), organs.end(), "kidney_left"), organs.end());
    EXPECT_EQ(window->viewport()->settings().importance, render::ImportanceMode::Distance);
    ASSERT_TRUE(window->applyPreset("skin-bone"));
    EXPECT_TRUE(focusNames().empty());
    ASSERT_TRUE(window->applyPreset("vessels")) << window->lastError().toStdString();
    const auto vessels = focusNames();
    ASSERT_EQ(vessels.size(), 1u) << "all vessels as one surface";
    EXPECT_NE(vessels[0].find("aorta"), std::string::npos);
    EXPECT_EQ(vessels[0].find("liver"), std::string::npos);
    // A preset saved from the current view gives the same layers back.
    const std::string path = test::outputDir() + "/gui-preset.json";
    app::savePreset(path, "mine", window->viewport()->settings(), true);
    ASSERT_TRUE(window->applyPreset("skin-bone"));
    ASSERT_TRUE(window->applyPreset(QString::fromStdString(path)));
    EXPECT_EQ(focusNames(), vessels);
    EXPECT_TRUE(QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs))
        << "and it renders";
    EXPECT_TRUE(window->lastError().isEmpty()) << window->lastError().toStdString();
}

TEST_F(GuiTest, EveryPanelSettingRoundTripsThroughTheSliderTheSessionAndTheCli) {
    // The schema's rows that a panel shows with a slider, each with the slider that shows it: a
    // row added to the schema with a panel reach and no slider here fails the walk.
    const std::map<Setting, const char*> sliders = {
        {Setting::RadiusMm, "radiusSlider"},
        {Setting::ContextWeight, "weightSlider"},
        {Setting::DistanceScaleMm, "distanceScaleSlider"},
        {Setting::FocusDepthMm, "focusDepthSlider"},
        {Setting::MaxProximityMm, "maxProximitySlider"},
        {Setting::Border, "borderSlider"},
        {Setting::InnerContextOpacity, "innerContextSlider"}};
    openHead();
    std::map<Setting, double> chosen;  // a tick a third of the way along each reach
    for (const SettingRow& row : settingsSchema()) {
        if (row.panel.step <= 0 || row.parts.empty())
            continue;
        const Setting id = row.parts.front().id;
        ASSERT_TRUE(sliders.count(id))
            << row.key << " has a panel reach but no slider in this walk";
        auto* slider = window->findChild<QSlider*>(sliders.at(id));
        ASSERT_TRUE(slider) << row.key;
        const int tick = slider->minimum() + (slider->maximum() - slider->minimum()) / 3;
        slider->setValue(tick);
        chosen[id] = sliderValue(id, tick);
        Session now;
        now.view = window->viewport()->settings();
        ASSERT_FALSE(row.get(now).numbers.empty()) << row.key;
        EXPECT_DOUBLE_EQ(row.get(now).numbers.front(), chosen[id])
            << row.key << ": the slider sets it";
    }
    ASSERT_EQ(chosen.size(), sliders.size()) << "every slider stands for a schema row";
    // Saved by the window, read back by the CLI's reader, reopened by another window.
    const QString path = QString::fromStdString(test::outputDir()) + "/gui-panel-walk.json";
    QFile::remove(path);
    ASSERT_TRUE(window->saveSession(path)) << window->lastError().toStdString();
    const Session read = readSession(path.toStdString());
    for (const SettingRow& row : settingsSchema()) {
        if (row.panel.step <= 0 || row.parts.empty())
            continue;
        EXPECT_DOUBLE_EQ(row.get(read).numbers.front(), chosen.at(row.parts.front().id)) << row.key;
    }
    const test::CliResult cli =
        test::runCli({"--session", path.toStdString(), "--size", "64x48", "--save-session",
                      test::outputDir() + "/gui-panel-walk-cli.json", "--force"});
    ASSERT_EQ(cli.status, 0) << cli.err;
    const Session viaCli = readSession(test::outputDir() + "/gui-panel-walk-cli.json");
    MainWindow other;
    other.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&other));
    QSignalSpy loaded(&other, &MainWindow::studyLoaded);
    other.openSession(path);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << other.lastError().toStdString();
    for (const auto& [id, name] : sliders) {
        const SettingRow& row = settingRow(id);
        EXPECT_DOUBLE_EQ(row.get(viaCli).numbers.front(), chosen.at(id))
            << row.key << " through the CLI";
        EXPECT_EQ(other.findChild<QSlider*>(name)->value(), sliderPosition(id, chosen.at(id)))
            << row.key << ": the reopened window's slider";
    }
}

TEST_F(GuiTest, ControlsTakeTheSchemasRangesAndOneZoomReach) {
    openHead();
    // Each Hotspot slider spans its row's panel range, in its steps; what it sets is the tick's
    // value exactly (57 hundredths are 0.57).
    const std::pair<const char*, Setting> sliders[] = {
        {"radiusSlider", Setting::RadiusMm},
        {"weightSlider", Setting::ContextWeight},
        {"distanceScaleSlider", Setting::DistanceScaleMm},
        {"focusDepthSlider", Setting::FocusDepthMm},
        {"maxProximitySlider", Setting::MaxProximityMm},
        {"borderSlider", Setting::Border},
        {"innerContextSlider", Setting::InnerContextOpacity}};
    for (const auto& [name, setting] : sliders) {
        auto* slider = window->findChild<QSlider*>(name);
        ASSERT_TRUE(slider) << name;
        const PanelRange& panel = settingRow(setting).panel;
        EXPECT_NEAR(slider->minimum() * panel.step, panel.min, 1e-9) << name;
        EXPECT_NEAR(slider->maximum() * panel.step, panel.max, 1e-9) << name;
    }
    window->findChild<QSlider*>("weightSlider")->setValue(57);
    EXPECT_EQ(window->viewport()->settings().contextWeight, 0.57);
    // The inner context: off by default, its tick turns it on (docs/RENDERING.md, 7.9).
    auto* inner = window->findChild<QCheckBox*>("innerContextOn");
    ASSERT_TRUE(inner);
    EXPECT_FALSE(inner->isChecked());
    EXPECT_FALSE(window->viewport()->settings().innerContext);
    inner->setChecked(true);
    EXPECT_TRUE(window->viewport()->settings().innerContext);
    auto* cutWindow = window->cropPanel()->findChild<QDoubleSpinBox*>("cutWindow");
    EXPECT_EQ(cutWindow->minimum(), settingRange(Setting::CutWindow).min);
    EXPECT_EQ(cutWindow->maximum(), settingRange(Setting::CutWindow).max);
    auto* iso = window->layersPanel()->findChild<QDoubleSpinBox*>("isoValue");
    EXPECT_EQ(iso->maximum(), settingRange(Setting::IsoHu).max);

    // The View menu and the wheel stop at the same zoom, kZoomMin and kZoomMax.
    QAction *in = nullptr, *out = nullptr;
    for (QAction* a : window->findChildren<QAction*>()) {
        if (a->text() == "Zoo&m In")
            in = a;
        if (a->text() == "Zoom &Out")
            out = a;
    }
    ASSERT_TRUE(in && out);
    auto zoom = [&] { return window->viewport()->settings().camera.zoom; };
    for (int i = 0; i < 40; ++i)
        in->trigger();
    EXPECT_DOUBLE_EQ(zoom(), kZoomMax);
    for (int i = 0; i < 60; ++i)
        out->trigger();
    EXPECT_DOUBLE_EQ(zoom(), kZoomMin);
    auto wheel = [&](int notches) {
        const QPointF at(window->viewport()->width() / 2.0, window->viewport()->height() / 2.0);
        QWheelEvent e(at, window->viewport()->mapToGlobal(at), {}, {0, 120 * notches}, Qt::NoButton,
                      Qt::NoModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(window->viewport(), &e);
    };
    wheel(200);
    EXPECT_DOUBLE_EQ(zoom(), kZoomMax);
    wheel(-200);
    EXPECT_DOUBLE_EQ(zoom(), kZoomMin);
}

TEST_F(GuiTest, MeshFileAddsAFocusLayerShownInTheView) {
    // A 40 mm cube around the head's centre, in LPS mm, through the Layers panel's mesh path.
    openHead();
    const Vec3 c = window->study()->volume.grid.centerLps();
    const std::filesystem::path path = std::filesystem::path(test::outputDir()) / "gui-cube.obj";
    {
        std::ofstream f(path);
        for (int i = 0; i < 8; ++i)
            f << "v " << c.x + ((i & 1) ? 20 : -20) << " " << c.y + ((i & 2) ? 20 : -20) << " "
              << c.z + ((i & 4) ? 20 : -20) << "\n";
        f << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    }
    const std::size_t before = window->viewport()->settings().layers.size();
    QSignalSpy added(window.get(), &MainWindow::meshAdded),
        failed(window.get(), &MainWindow::meshFailed);
    window->addMeshLayer(QString::fromStdString(path.string()));
    ASSERT_TRUE(QTest::qWaitFor([&] { return added.count() + failed.count() > 0; }, kWaitMs))
        << "no outcome";
    ASSERT_EQ(added.count(), 1) << window->lastError().toStdString();
    const auto& layers = window->viewport()->settings().layers;
    ASSERT_EQ(layers.size(), before + 1);
    EXPECT_EQ(layers.back().source, render::LayerSource::Mesh);
    EXPECT_EQ(layers.back().role, render::LayerRole::Focus);
    EXPECT_EQ(layers.back().meshPath, path.string());
    EXPECT_EQ(window->layersPanel()->layers(), layers);
    EXPECT_TRUE(window->viewport()->hasRenderedVolume());
}

TEST_F(GuiTest, BadFolderShowsDialogAndKeepsTheStudy) {
    openHead();
    const Study* shown = window->study();
    QSignalSpy failed(window.get(), &MainWindow::loadFailed);
    window->openStudy(StudyRequest{"/no/such/dicom", "", "", "", "", ""});
    ASSERT_TRUE(QTest::qWaitFor([&] { return failed.count() > 0; }, kWaitMs));
    EXPECT_NE(window->lastError().toStdString().find("/no/such/dicom"), std::string::npos);
    EXPECT_EQ(window->study(), shown);
    EXPECT_TRUE(window->viewport()->hasRenderedVolume());
}

TEST_F(GuiTest, SeriesBrowserListsTheFolderAndOpensTheChosenSeries) {
    REQUIRE_SHARED_DATA();
    // seg/dcmqi holds nine series (CTs, SEGs); the browser lists the image series with their
    // metadata, sorted as asked, and a double-click opens the one chosen.
    QSignalSpy listed(window.get(), &MainWindow::seriesListed);
    window->browseFolder(QString::fromStdString(test::sharedData("seg/dcmqi")));
    ASSERT_TRUE(QTest::qWaitFor([&] { return listed.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    SeriesBrowser* browser = window->seriesBrowser();
    ASSERT_TRUE(browser);
    QTableWidget* table = browser->table();
    EXPECT_GE(table->rowCount(), 5);
    const std::string wanted =
        "1.2.392.200103.20080913.113635.1.2009.6.22.21.43.10.23430.1";  // ct-3slice
    int row = -1;
    for (int r = 0; r < table->rowCount(); ++r)
        if (table->item(r, 5)->data(Qt::UserRole).toString().toStdString() == wanted)
            row = r;
    ASSERT_GE(row, 0) << "the 3-slice CT is listed";
    EXPECT_EQ(table->item(row, 6)->text(), "CT");
    EXPECT_EQ(table->item(row, 9)->text(), "3");
    // Sorting by slice count puts the rows in numeric order.
    table->sortItems(9, Qt::DescendingOrder);
    for (int r = 1; r < table->rowCount(); ++r)
        EXPECT_GE(table->item(r - 1, 9)->text().toInt(), table->item(r, 9)->text().toInt());
    for (int r = 0; r < table->rowCount(); ++r)
        if (table->item(r, 5)->data(Qt::UserRole).toString().toStdString() == wanted)
            row = r;
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    ASSERT_TRUE(QTest::qWaitForWindowExposed(browser));
    table->scrollToItem(table->item(row, 5));
    const QRect cell = table->visualItemRect(table->item(row, 5));
    QTest::mouseClick(table->viewport(), Qt::LeftButton, {}, cell.center());
    QTest::mouseDClick(table->viewport(), Qt::LeftButton, {}, cell.center());
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_EQ(window->study()->volume.study.seriesUid, wanted);
    EXPECT_EQ(window->study()->volume.grid.dims[2], 3);

    // A segmentation's row opens the series it references, with its segments.
    window->browseFolder(QString::fromStdString(test::sharedData("seg/dcmqi")));
    ASSERT_TRUE(QTest::qWaitFor([&] { return listed.count() > 1; }, kWaitMs));
    browser = window->seriesBrowser();
    table = browser->table();
    int segRow = -1;
    for (int r = 0; r < table->rowCount(); ++r)
        if (table->item(r, 5)->text() == "Liver Segmentation")
            segRow = r;
    ASSERT_GE(segRow, 0);
    EXPECT_EQ(table->item(segRow, 6)->text(), "SEG");
    table->selectRow(segRow);
    QMetaObject::invokeMethod(browser, [browser] {
        browser->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Open)->click();
    });
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 1; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_EQ(window->study()->volume.study.seriesUid, wanted);
    ASSERT_TRUE(window->study()->labels);
    EXPECT_EQ(window->study()->labels->segments.at(0).name, "Liver");
}

// ---- BackgroundTask: the one way the window runs work off the UI thread ----------------------

// Collects what a task delivers.
struct Delivered {
    std::vector<int> values;
    QStringList errors;
    int cancelled = 0;
    int total() const { return int(values.size()) + int(errors.size()) + cancelled; }
};

BackgroundTask<int>::Handlers collect(Delivered& d) {
    return {.done = [&d](int&& v) { d.values.push_back(v); },
            .failed = [&d](const QString& e) { d.errors << e; },
            .cancelled = [&d] { ++d.cancelled; }};
}

TEST(BackgroundTask, AResultOfAnEarlierRunIsDroppedAndTheLatestDelivered) {
    QObject context;
    Delivered d;
    BackgroundTask<int> task(&context, collect(d));
    std::atomic<bool> release{false};
    const std::uint64_t first = task.start([&release] {  // still working when the second starts
        while (!release.load())
            QThread::msleep(5);
        return 1;
    });
    const std::uint64_t second = task.start([] { return 2; });
    EXPECT_NE(first, second);
    ASSERT_TRUE(QTest::qWaitFor([&] { return d.total() > 0; }, 10000));
    release = true;
    task.waitForFinished();
    QTest::qWait(100);  // the first run's outcome has had every chance to arrive
    EXPECT_EQ(d.values, std::vector<int>{2});
    EXPECT_EQ(d.total(), 1);
    EXPECT_FALSE(task.isRunning());
}

TEST(BackgroundTask, AbandonedRunDeliversNothing) {
    QObject context;
    Delivered d;
    BackgroundTask<int> task(&context, collect(d));
    task.start([](const TaskControl& c) {
        while (!c.stopRequested())
            QThread::msleep(5);
        return 3;  // it stopped, but returns a value all the same: dropped
    });
    EXPECT_TRUE(task.isRunning());
    task.abandon();  // what a window does when another study replaces the one this was for
    EXPECT_FALSE(task.isRunning());
    task.waitForFinished();
    QTest::qWait(100);
    EXPECT_EQ(d.total(), 0);
}

TEST(BackgroundTask, CancelStopsTheWorkerAndSaysSo) {
    QObject context;
    Delivered d;
    BackgroundTask<int> task(&context, collect(d));
    std::atomic<int> polls{0};
    task.start([&polls](const TaskControl& c) -> int {
        while (true) {
            ++polls;
            if (c.stopRequested())
                throw Cancelled();
            QThread::msleep(5);
        }
    });
    ASSERT_TRUE(QTest::qWaitFor([&] { return polls.load() > 2; }, 10000));
    task.cancel();
    ASSERT_TRUE(QTest::qWaitFor([&] { return d.total() > 0; }, 10000));
    EXPECT_EQ(d.cancelled, 1);
    EXPECT_TRUE(d.values.empty());
    EXPECT_TRUE(d.errors.empty());
}

TEST(BackgroundTask, AnErrorArrivesAsItsMessage) {
    QObject context;
    Delivered d;
    BackgroundTask<int> task(&context, collect(d));
    task.start([]() -> int { throw InputError("/data/ct.nii: the header says 4 dimensions"); });
    ASSERT_TRUE(QTest::qWaitFor([&] { return d.total() > 0; }, 10000));
    ASSERT_EQ(d.errors.size(), 1);
    EXPECT_EQ(d.errors.front(), "/data/ct.nii: the header says 4 dimensions");
    EXPECT_TRUE(d.values.empty());
    // The task runs again after a failure.
    task.start([] { return 5; });
    ASSERT_TRUE(QTest::qWaitFor([&] { return d.total() > 1; }, 10000));
    EXPECT_EQ(d.values, std::vector<int>{5});
}

TEST(BackgroundTask, NothingArrivesAfterTheTaskIsGone) {
    QObject context;
    Delivered d;
    std::atomic<bool> release{false};
    {
        BackgroundTask<int> task(&context, collect(d));
        task.start([&release](const TaskControl& c) {
            while (!release.load() && !c.stopRequested())
                QThread::msleep(5);
            return 6;
        });
    }  // destroyed: it asked the worker to stop and waited for it
    QTest::qWait(100);
    EXPECT_EQ(d.total(), 0);
}

// The hostile corpus (tests/support/HostileCorpus.h) through the window's own open paths: volume
// files as the study's volume, label maps as its labels (on the head sample), label-name files as
// its names (on the abdomen sample), meshes as a mesh layer (the path the Layers panel's "Mesh
// file..." takes), and hostile DICOM series (tests/support/HostileDicom.h) as a folder opened
// from the File menu. Each refused input gives a dialog naming the file and leaves the study (and
// its layers) on screen; nothing is written beside the inputs. Inputs the readers accept open
// (those with a warning must), then the head sample is opened again (an accepted mesh is taken
// off again). Not tried here, as the window has no path for them that a test can drive: transfer
// functions, over-long names, and inputs refused only under a smaller volume budget than the
// window's. Each label-name file loads the whole abdomen sample: to keep the test under a minute,
// only the first kLabelNameFiles of them (every group's, in order) are opened.
class WindowCorpus : public test::hostile::Corpus {
  public:
    explicit WindowCorpus(MainWindow* w) : window(w) {}
    MainWindow* window;
    const Study* head = nullptr;
    static constexpr int kLabelNameFiles = 6;
    int dialogs = 0, opened = 0, refusedByWindow = 0, notTried = 0, sampledOut = 0,
        labelNameFiles = 0;
    int meshFiles = 0, dicomSeries = 0;

    void reopenHead() {
        QSignalSpy loaded(window, &MainWindow::studyLoaded);
        window->openStudy(StudyRequest{});
        ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
            << window->lastError().toStdString();
        ASSERT_TRUE(
            QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
        head = window->study();
    }

  protected:
    using Files = std::map<std::string, std::pair<int, std::uintmax_t>>;
    Files listing() const {
        Files out;
        for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
            std::error_code ec;
            const std::uintmax_t size =
                e.is_regular_file(ec) && !e.is_symlink(ec) ? e.file_size(ec) : 0;
            out[e.path().string()] = {int(e.symlink_status(ec).type()), size};
        }
        return out;
    }
    std::optional<StudyRequest> request(const std::string& group, const std::filesystem::path& p,
                                        test::hostile::Reader reader) {
        const std::string ext = p.extension().string();
        if (ext == ".tsv" && ++labelNameFiles > kLabelNameFiles) {
            ++sampledOut;
            --notTried;  // counted apart
            return std::nullopt;
        }
        if (ext == ".tsv")
            return StudyRequest{"", "", "", "", p.string(), "abdomen"};
        if (reader == test::hostile::Reader::Other && group == "label maps")
            reader = test::hostile::Reader::Labels;
        if (reader == test::hostile::Reader::Other && ext != ".json" && ext != ".stl" &&
            ext != ".obj" && ext != ".ply" && p.filename().string().size() < 255)
            reader = test::hostile::Reader::Volume;
        if (reader == test::hostile::Reader::Volume)
            return StudyRequest{"", "", p.string(), "", "", ""};
        if (reader == test::hostile::Reader::Labels)
            return StudyRequest{"", "", "", p.string(), "", "head"};
        return std::nullopt;
    }
    // A dialog is showing the last error, which names `p` (a file by its name or folder, a folder
    // by its path) and holds every word; the head is shown.
    void expectDialog(const std::filesystem::path& p, const std::vector<std::string>& words = {},
                      bool folder = false) {
        const std::string m = window->lastError().toStdString();
        EXPECT_TRUE(folder ? m.find(p.string()) != std::string::npos
                           : m.find(p.filename().string()) != std::string::npos ||
                                 m.find(p.parent_path().string()) != std::string::npos)
            << "the message should name " << p << ": " << m;
        for (const std::string& w : words)
            EXPECT_NE(m.find(w), std::string::npos) << p << ": \"" << w << "\" in: " << m;
        bool shown = false;
        for (QMessageBox* box : window->findChildren<QMessageBox*>()) {
            shown = shown || (box->isVisible() && box->text() == window->lastError());
            box->close();
        }
        EXPECT_TRUE(shown) << p << ": no dialog";
        EXPECT_EQ(window->study(), head) << p << ": the study on screen was replaced";
        EXPECT_TRUE(window->viewport()->hasRenderedVolume()) << p << ": the view no longer renders";
        ++dialogs;
        QTest::qWait(1);
    }
    // Opens `r`; true if it opened, false if it gave a dialog naming `p` and kept the head.
    bool open(const StudyRequest& r, const std::filesystem::path& p) {
        const Files before = listing();
        QSignalSpy loaded(window, &MainWindow::studyLoaded),
            failed(window, &MainWindow::loadFailed);
        window->openStudy(r);
        EXPECT_TRUE(QTest::qWaitFor([&] { return loaded.count() + failed.count() > 0; }, 30000))
            << p << ": no outcome";
        EXPECT_EQ(listing(), before) << p << ": something was written or removed beside the inputs";
        if (loaded.count() > 0) {
            ++opened;
            EXPECT_TRUE(
                QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs))
                << p << " opens but does not render";
            reopenHead();
            return true;
        }
        expectDialog(p);
        return false;
    }
    // Adds `p` as a mesh layer as the Layers panel does; true if it was added (and is taken off
    // again), false if it gave a dialog naming `p` and kept the study and its layers.
    bool addMesh(const std::filesystem::path& p) {
        const Files before = listing();
        const render::ViewSettings shown = window->viewport()->settings();
        QSignalSpy added(window, &MainWindow::meshAdded), failed(window, &MainWindow::meshFailed);
        window->addMeshLayer(QString::fromStdString(p.string()));
        EXPECT_TRUE(QTest::qWaitFor([&] { return added.count() + failed.count() > 0; }, 30000))
            << p << ": no outcome";
        EXPECT_EQ(listing(), before) << p << ": something was written or removed beside the inputs";
        ++meshFiles;
        if (added.count() > 0) {
            ++opened;
            const std::vector<render::Layer>& layers = window->viewport()->settings().layers;
            EXPECT_EQ(layers.size(), shown.layers.size() + 1)
                << p << ": " << window->lastError().toStdString();
            if (!layers.empty()) {
                EXPECT_EQ(layers.back().meshPath, p.string());
            }
            EXPECT_EQ(window->layersPanel()->layers(), layers) << "the Layers panel lists the mesh";
            window->viewport()->setSettings(shown);  // the head's own layers again
            window->layersPanel()->setLayers(shown.layers);
            return true;
        }
        EXPECT_EQ(failed.takeFirst().at(0).toString(), window->lastError());
        expectDialog(p);
        EXPECT_EQ(window->viewport()->settings().layers, shown.layers)
            << p << ": the layers changed";
        EXPECT_EQ(window->layersPanel()->layers(), shown.layers)
            << p << ": the Layers panel changed";
        return false;
    }

  public:
    // Each hostile DICOM series opened as File > Open DICOM Folder does: a dialog naming the
    // folder's file, with the reason's words; the head stays.
    void dicomFolders() {
        for (const test::dicom::HostileSeries& h : test::dicom::hostileSeries(dir / "dicom")) {
            const Files before = listing();
            QSignalSpy loaded(window, &MainWindow::studyLoaded),
                failed(window, &MainWindow::loadFailed), listed(window, &MainWindow::seriesListed);
            window->browseFolder(QString::fromStdString(h.folder.string()));
            EXPECT_TRUE(QTest::qWaitFor(
                [&] { return loaded.count() + failed.count() + listed.count() > 0; }, 60000))
                << h.folder << ": no outcome";
            EXPECT_EQ(listing(), before)
                << h.folder << ": something was written or removed in the folder";
            ++dicomSeries;
            EXPECT_EQ(listed.count(), 0)
                << h.folder << ": listed as several series instead of refused";
            if (loaded.count() > 0 || listed.count() > 0) {
                ADD_FAILURE() << h.folder << ": opened, though the reader refuses it";
                for (QDialog* d : window->findChildren<QDialog*>())
                    d->close();
                reopenHead();
                continue;
            }
            expectDialog(h.folder, h.words, true);  // the folder, or a file in it
        }
    }

  protected:
    void refused(test::hostile::Tally& t, const std::filesystem::path& p,
                 const test::hostile::Call& call, const std::vector<std::string>&) override {
        if (call.reader == test::hostile::Reader::Mesh && !call.budget) {
            EXPECT_FALSE(addMesh(p)) << p << ": the window added a mesh the reader refuses";
            ++t.refused;
            return;
        }
        const auto r = request(t.group, p, call.reader);
        if (!r || call.budget) {
            ++notTried;
            return;
        }
        EXPECT_FALSE(open(*r, p)) << p << ": the window opened what the reader refuses";
        ++t.refused;
    }
    void accepted(test::hostile::Tally& t, const std::filesystem::path& p,
                  const std::function<std::vector<std::string>()>&,
                  const std::string& warning) override {
        const std::string ext = p.extension().string();
        const bool mesh = ext == ".obj" || ext == ".ply" || ext == ".stl";
        const auto r = request(t.group, p, test::hostile::Reader::Other);
        if (!r && !mesh) {
            ++notTried;
            return;
        }
        if (mesh ? addMesh(p) : open(*r, p)) {
            ++t.accepted;
            if (!warning.empty())
                ++t.warned;
        } else {
            EXPECT_TRUE(warning.empty())
                << p << ": read with a warning by the reader, so the window must open it";
            ++refusedByWindow;
        }
    }
};

TEST_F(GuiTest, HostileCorpusGivesDialogsAndKeepsTheStudy) {
    WindowCorpus corpus(window.get());
    corpus.dir = std::filesystem::path(test::outputDir()) / "gui-hostile";
    std::filesystem::remove_all(corpus.dir);
    std::filesystem::create_directories(corpus.dir);
    corpus.reopenHead();
    corpus.meshes();
    corpus.boundedReading();
    corpus.budget();
    corpus.volumeFiles();
    corpus.labelMaps();
    corpus.dicomFolders();
    std::printf(
        "[window corpus] %d inputs opened: %d refused with a dialog, %d opened, %d read by the "
        "readers but "
        "refused by the window (naming the file); %d meshes and %d DICOM series among them; %d not "
        "tried "
        "(no window path), %d label-name files left out\n",
        corpus.dialogs + corpus.opened, corpus.dialogs, corpus.opened, corpus.refusedByWindow,
        corpus.meshFiles, corpus.dicomSeries, corpus.notTried, corpus.sampledOut);
    EXPECT_GT(corpus.dialogs, 60);
    EXPECT_GE(corpus.meshFiles, 20) << "the mesh group went through the window's mesh path";
    EXPECT_EQ(corpus.dicomSeries, 8);
    EXPECT_EQ(window->study(), corpus.head);
}

TEST(GuiGraphics, ShaderThatDoesNotBuildShowsDialogNotABlackView) {
    // A copy of the shaders with a broken compositing shader, as a bad installation would have.
    namespace fs = std::filesystem;
    const fs::path copy = fs::path(test::outputDir()) / "gui-broken-shaders";
    fs::remove_all(copy);
    fs::copy(CLEARVIEW_SHADER_SOURCE_DIR, copy, fs::copy_options::recursive);
    {
        std::ofstream f(copy / "composite.frag", std::ios::app);
        f << "this is not GLSL;\n";
    }
    qputenv("CLEARVIEW_SHADER_DIR", QByteArray::fromStdString(copy.string()));
    setUpRender();  // as the program does at start: the shaders from that folder
    MainWindow window;
    window.resize(600, 400);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    qunsetenv("CLEARVIEW_SHADER_DIR");
    setUpRender();
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return !window.viewport()->graphicsError().isEmpty(); }, 20000));
    EXPECT_NE(window.viewport()->graphicsError().toStdString().find("composite.frag:"),
              std::string::npos)
        << window.viewport()->graphicsError().toStdString();
    const auto boxes = window.findChildren<QMessageBox*>();
    ASSERT_FALSE(boxes.empty()) << "a dialog tells the user";
    EXPECT_TRUE(boxes.front()->text().contains("composite.frag"));
    EXPECT_FALSE(window.viewport()->hasRenderedVolume());
}

}  // namespace
}  // namespace clearview::app
