// The reading room's layouts and overlays in the real window under Xvfb: each layout shows its
// views, a session reopens its layout, splitters and zoom; the slice views' texts never cover one
// another at the usual screen sizes; the 3D ruler joins the Measurements table and its CSV; the
// Study Information lists the GE head's acquisition as its files give it; the status bar's fields
// keep their text whole at 1366x768. Each test saves what the window shows in the build's test
// output (room-*.png).
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QMouseEvent>
#include <QSignalSpy>
#include <QSplitter>
#include <QStatusBar>
#include <QTableWidget>
#include <QTest>
#include <QTextBrowser>

#include <fstream>
#include <memory>
#include <sstream>

#include "GuiTestMain.h"
#include "app/common/Session.h"
#include "app/gui/MainWindow.h"
#include "app/gui/MeasurementStore.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/StatusField.h"
#include "app/gui/StudyInfo.h"
#include "app/gui/Viewport.h"
#include "core/Error.h"
#include "support/Paths.h"

namespace clearview::app {
namespace {

void hover(QWidget* w, QPointF at) {
    QMouseEvent e(QEvent::MouseMove, at, w->mapToGlobal(at), Qt::NoButton, Qt::NoButton,
                  Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

class ReadingRoomGuiTest : public ::testing::Test {
  protected:
    void SetUp() override { window = makeWindow(1600, 1000); }

    static std::unique_ptr<MainWindow> makeWindow(int w, int h) {
        auto win = std::make_unique<MainWindow>();
        win->resize(w, h);
        win->show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(win.get()));
        return win;
    }

    static void open(MainWindow* w, const StudyRequest& r) {
        QSignalSpy loaded(w, &MainWindow::studyLoaded);
        w->openStudy(r);
        ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
            << w->lastError().toStdString();
        QTest::qWait(80);
    }
    void openAbdomen() { open(window.get(), StudyRequest{"", "", "", "", "", "abdomen"}); }

    // The View > Layout entry with this shortcut, as a user picks it.
    void layoutByShortcut(int key) {
        for (QAction* a : window->findChildren<QAction*>())
            if (a->shortcut() == QKeySequence(Qt::CTRL | key)) {
                a->trigger();
                QTest::qWait(80);  // the splitters lay the views out
                return;
            }
        ADD_FAILURE() << "no action has the shortcut Ctrl+" << char(key);
    }
    void shot(const std::string& name, MainWindow* w = nullptr) {
        QTest::qWait(50);
        (w ? w : window.get())
            ->grab()
            .save(QString::fromStdString(test::outputDir() + "/room-" + name + ".png"));
    }
    SliceView* view(SliceOrientation o) const { return window->sliceDock()->view(o); }

    std::unique_ptr<MainWindow> window;
};

// Sizes equal up to the splitter's scaling to another total: each share within 2 px of it.
void expectSameShares(const std::vector<int>& got, const std::vector<int>& want) {
    ASSERT_EQ(got.size(), want.size());
    ASSERT_FALSE(want.empty());
    double totalGot = 0, totalWant = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
        totalGot += got[i];
        totalWant += want[i];
    }
    for (std::size_t i = 0; i < got.size(); ++i)
        EXPECT_NEAR(got[i] * totalWant / totalGot, want[i], 2) << "size " << i;
}

bool shownWithArea(const QWidget* w) {
    return w->isVisible() && w->width() > 50 && w->height() > 50;
}

TEST_F(ReadingRoomGuiTest, EachLayoutShowsItsViews) {
    openAbdomen();
    SliceDock* dock = window->sliceDock();
    QWidget* threeD = window->viewport();
    SliceView *ax = view(SliceOrientation::Axial), *cor = view(SliceOrientation::Coronal),
              *sag = view(SliceOrientation::Sagittal), *obl = view(SliceOrientation::Oblique);
    struct Case {
        int key;
        SliceLayout layout;
        std::vector<const QWidget*> shown, hidden;
        const char* name;
    };
    const Case cases[] = {
        {Qt::Key_7, SliceLayout::ThreeDAlone, {threeD}, {ax, cor, sag, obl}, "3d"},
        {Qt::Key_8, SliceLayout::OneByThree, {ax, cor, sag}, {threeD, obl}, "1x3"},
        {Qt::Key_1, SliceLayout::ThreeDAndSlices, {threeD, ax, cor, sag}, {obl}, "3d-and-slices"},
        {Qt::Key_2, SliceLayout::TwoByTwo, {ax, cor, sag, obl}, {threeD}, "2x2"},
    };
    for (const Case& c : cases) {
        layoutByShortcut(c.key);
        SCOPED_TRACE(c.name);
        EXPECT_EQ(dock->sliceLayout(), c.layout);
        for (const QWidget* w : c.shown)
            EXPECT_TRUE(shownWithArea(w))
                << w->objectName().toStdString() << " " << w->width() << "x" << w->height();
        for (const QWidget* w : c.hidden)
            EXPECT_FALSE(w->isVisible()) << w->objectName().toStdString();
        shot(std::string("layout-") + c.name);
    }
    // The 3D view alone fills the reading area; the three slices share one row.
    layoutByShortcut(Qt::Key_7);
    EXPECT_GT(threeD->height(), dock->height() * 85 / 100);
    layoutByShortcut(Qt::Key_8);
    EXPECT_EQ(ax->mapTo(dock, QPoint()).y(), sag->mapTo(dock, QPoint()).y());
    EXPECT_GT(ax->height(), dock->height() * 85 / 100);
    EXPECT_NEAR(ax->width(), sag->width(), 3);
    EXPECT_FALSE(ax->image().isNull() || cor->image().isNull() || sag->image().isNull());
}

TEST_F(ReadingRoomGuiTest, ASessionReopensItsLayoutSplittersAndZoom) {
    openAbdomen();
    SliceDock* dock = window->sliceDock();
    layoutByShortcut(Qt::Key_8);  // 1x3
    auto* row = dock->findChild<QSplitter*>("sliceSplitter");
    ASSERT_TRUE(row);
    // The first handle of the row of slices dragged 90 px right, as a reader widens the axial.
    QSplitter* views = nullptr;
    for (QSplitter* s : dock->findChildren<QSplitter*>())
        if (s->isVisible() && s->orientation() == Qt::Horizontal && s->count() > 1 &&
            s->indexOf(view(SliceOrientation::Axial)) >= 0)
            views = s;
    ASSERT_TRUE(views);
    const int axialWidth = view(SliceOrientation::Axial)->width();
    QWidget* handle = views->handle(views->indexOf(view(SliceOrientation::Axial)) + 1);
    const QPoint mid(handle->width() / 2, handle->height() / 2);
    QTest::mousePress(handle, Qt::LeftButton, {}, mid);
    QMouseEvent move(QEvent::MouseMove, QPointF(mid + QPoint(90, 0)),
                     handle->mapToGlobal(QPointF(mid + QPoint(90, 0))), Qt::NoButton,
                     Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(handle, &move);
    QTest::mouseRelease(handle, Qt::LeftButton, {}, mid + QPoint(90, 0));
    QTest::qWait(50);
    ASSERT_NEAR(view(SliceOrientation::Axial)->width(), axialWidth + 90, 3);
    view(SliceOrientation::Coronal)->setZoomPan(2.5, 12, -7);
    view(SliceOrientation::Sagittal)->setZoomPan(0.5, 0, 0);
    const SliceViewState before = dock->state();
    const QString path = QString::fromStdString(test::outputDir()) + "/room-session.json";
    ASSERT_TRUE(window->saveSession(path)) << window->lastError().toStdString();
    const Session read = readSession(path.toStdString());
    EXPECT_EQ(read.sliceViews.layout, SliceLayout::OneByThree);
    EXPECT_EQ(read.sliceViews.topSizes, before.topSizes);
    EXPECT_EQ(read.sliceViews.zoom[1].zoom, 2.5);

    auto other = makeWindow(1600, 1000);
    QSignalSpy reopenedSignal(other.get(), &MainWindow::studyLoaded);
    other->openSession(path);
    ASSERT_TRUE(QTest::qWaitFor([&] { return reopenedSignal.count() > 0; }, kWaitMs))
        << other->lastError().toStdString();
    QTest::qWait(100);
    SliceDock* reopened = other->sliceDock();
    EXPECT_EQ(reopened->sliceLayout(), SliceLayout::OneByThree);
    const SliceViewState after = reopened->state();
    // The same sizes, scaled as a splitter scales them where the docks beside the reading area
    // took other widths (they follow their contents; the session keeps the splitters alone).
    expectSameShares(after.topSizes, before.topSizes);
    expectSameShares(after.rowSizes, before.rowSizes);
    EXPECT_EQ(reopened->view(SliceOrientation::Coronal)->zoom(), 2.5);
    EXPECT_EQ(reopened->view(SliceOrientation::Coronal)->panRightMm(), 12);
    EXPECT_EQ(reopened->view(SliceOrientation::Coronal)->panDownMm(), -7);
    EXPECT_EQ(reopened->view(SliceOrientation::Sagittal)->zoom(), 0.5);
    EXPECT_EQ(reopened->view(SliceOrientation::Axial)->zoom(), 1);
    shot("session-1x3-reopened", other.get());

    // The 2x2 layout with its rows moved, saved and reopened the same way.
    reopened->setSliceLayout(SliceLayout::TwoByTwo);
    QTest::qWait(80);
    auto* rows = reopened->findChild<QSplitter*>("sliceSplitter");
    rows->setSizes({rows->sizes()[0] - 120, rows->sizes()[1] + 120});
    QTest::qWait(30);
    const SliceViewState twoByTwo = reopened->state();
    const QString path2 = QString::fromStdString(test::outputDir()) + "/room-session-2x2.json";
    ASSERT_TRUE(other->saveSession(path2)) << other->lastError().toStdString();
    QSignalSpy loadedAgain(window.get(), &MainWindow::studyLoaded);
    window->openSession(path2);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loadedAgain.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    QTest::qWait(100);
    EXPECT_EQ(dock->sliceLayout(), SliceLayout::TwoByTwo);
    expectSameShares(dock->state().rowSizes, twoByTwo.rowSizes);
    expectSameShares(dock->state().topSizes, twoByTwo.topSizes);
    expectSameShares(dock->state().bottomSizes, twoByTwo.bottomSizes);
}

TEST_F(ReadingRoomGuiTest, OldSessionsOpenAndBadZoomIsRefused) {
    // A session from before the splitter sizes and zoom: the layout's own shares, zoom 1.
    const auto old = nlohmann::json::parse(R"({"version": 3, "slice_views": {"layout": "2x2"}})");
    const Session s = sessionFromJson(old, "old.json");
    EXPECT_EQ(s.sliceViews.layout, SliceLayout::TwoByTwo);
    EXPECT_TRUE(s.sliceViews.rowSizes.empty());
    EXPECT_EQ(s.sliceViews.zoom[0], SliceZoom{});
    const auto newer = nlohmann::json::parse(
        R"({"version": 3, "slice_views": {"layout": "1x3", "splitter_sizes": {"top": [300, 500, 400]},
            "zoom": {"coronal": {"zoom": 3, "pan_mm": [1.5, -2]}}}})");
    const Session n = sessionFromJson(newer, "new.json");
    EXPECT_EQ(n.sliceViews.layout, SliceLayout::OneByThree);
    EXPECT_EQ(n.sliceViews.topSizes, (std::vector<int>{300, 500, 400}));
    EXPECT_EQ(n.sliceViews.zoom[1], (SliceZoom{3, 1.5, -2}));
    // Written back as read.
    EXPECT_EQ(sessionFromJson(nlohmann::json::parse(sessionToJson(n).dump()), "again").sliceViews,
              n.sliceViews);
    auto refused = [](const char* text) {
        try {
            sessionFromJson(nlohmann::json::parse(text), "bad.json");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(refused(R"({"version": 3, "slice_views": {"zoom": {"axial": {"zoom": 100}}}})")
                  .find("slice_views.zoom.axial.zoom"),
              std::string::npos);
    EXPECT_NE(refused(R"({"version": 3, "slice_views": {"splitter_sizes": {"rows": [-4]}}})")
                  .find("slice_views.splitter_sizes.rows"),
              std::string::npos);
    EXPECT_NE(refused(R"({"version": 3, "slice_views": {"zoom": {"axail": {}}}})").find("axail"),
              std::string::npos);
}

// Every pair of the view's texts apart, each inside the view; returns how many there are.
std::size_t checkTexts(const SliceView* v) {
    const std::vector<QRectF> rects = v->textRects();
    for (std::size_t i = 0; i < rects.size(); ++i) {
        EXPECT_TRUE(QRectF(v->rect()).contains(rects[i]))
            << v->objectName().toStdString() << " text " << i << " leaves the view";
        for (std::size_t j = i + 1; j < rects.size(); ++j)
            EXPECT_FALSE(rects[i].intersects(rects[j]))
                << v->objectName().toStdString() << " " << v->width() << "x" << v->height()
                << ": texts " << i << " and " << j << " overlap";
    }
    return rects.size();
}

TEST_F(ReadingRoomGuiTest, SliceViewTextsNeverOverlap) {
    openAbdomen();
    for (const QSize size : {QSize(1366, 768), QSize(1600, 1000)}) {
        window->resize(size);
        QTest::qWait(100);
        for (int key : {Qt::Key_1, Qt::Key_2, Qt::Key_8, Qt::Key_3}) {
            layoutByShortcut(key);
            for (SliceView* v : window->sliceDock()->views()) {
                if (!v->isVisible())
                    continue;
                v->setZoomPan(1.75, 0, 0);  // the header at its longest: zoom shown
                // The readout under the cursor, near the bottom letter where they collided.
                hover(v, QPointF(v->width() / 2.0 - 20, v->height() - 12));
                QTest::qWait(10);
                SCOPED_TRACE(std::to_string(size.width()) + "x" + std::to_string(size.height()) +
                             " " + v->objectName().toStdString());
                // Four letters, the header and the readout: none dropped for want of room.
                EXPECT_EQ(checkTexts(v), 6u);
            }
            shot("texts-" + std::to_string(size.width()) + "-" + std::to_string(key - Qt::Key_0));
        }
    }
    // A view as small as a splitter lets it be still keeps its texts apart.
    layoutByShortcut(Qt::Key_1);
    window->resize(900, 600);
    QTest::qWait(100);
    for (SliceView* v : window->sliceDock()->views())
        if (v->isVisible()) {
            hover(v, QPointF(10, v->height() - 10));
            checkTexts(v);
        }
}

TEST_F(ReadingRoomGuiTest, TheRulerJoinsTheMeasurementsTableAndCsv) {
    if (!window->viewport()->graphicsError().isEmpty())
        GTEST_SKIP() << "no OpenGL 4.5: " << window->viewport()->graphicsError().toStdString();
    open(window.get(), StudyRequest{});  // the bundled head
    ASSERT_TRUE(QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    Viewport* v = window->viewport();
    v->setRulerMode(true);
    QSignalSpy measured(v, &Viewport::rulerMeasured);
    QTest::mouseClick(v, Qt::LeftButton, {}, QPoint(v->width() / 2 - 60, v->height() / 2));
    QTest::mouseClick(v, Qt::LeftButton, {}, QPoint(v->width() / 2 + 50, v->height() / 2 + 30));
    ASSERT_EQ(measured.count(), 1);
    const double mm = measured.first().at(0).toDouble();
    ASSERT_EQ(v->rulerPoints().size(), 2u);
    const Vec3 a = v->rulerPoints()[0], b = v->rulerPoints()[1];
    const auto& list = window->sliceDock()->measurements()->list();
    ASSERT_EQ(list.size(), 1u);
    EXPECT_TRUE(list[0].in3D);
    EXPECT_NEAR(lengthMm(list[0]), mm, 1e-9);
    auto* table = window->findChild<QTableWidget*>("measurementTable");
    ASSERT_TRUE(table);
    ASSERT_EQ(table->rowCount(), 1);
    const QString figures = table->item(0, 3)->text();
    EXPECT_TRUE(figures.startsWith(QString::number(mm, 'f', 1) + " mm")) << figures.toStdString();
    EXPECT_TRUE(figures.contains(
        QString("%1, %2, %3").arg(a.x, 0, 'f', 1).arg(a.y, 0, 'f', 1).arg(a.z, 0, 'f', 1)))
        << figures.toStdString();
    EXPECT_EQ(table->item(0, 2)->text(), "3D view");
    // On no slice: the slice views do not draw it.
    for (SliceView* s : window->sliceDock()->views())
        EXPECT_FALSE(liesOn(list[0], s->plane(), window->study()->volume.grid));
    const QString csvPath = QString::fromStdString(test::outputDir()) + "/room-ruler.csv";
    QFile::remove(csvPath);
    ASSERT_TRUE(window->exportMeasurements(csvPath)) << window->lastError().toStdString();
    std::ifstream in(csvPath.toStdString());
    std::stringstream text;
    text << in.rdbuf();
    char row[256];
    std::snprintf(row, sizeof row, "1,length,3d,,%.2f,", mm);
    EXPECT_NE(text.str().find(row), std::string::npos) << text.str();
    char ends[160];
    std::snprintf(ends, sizeof ends, "\"%.2f %.2f %.2f; %.2f %.2f %.2f\"", a.x, a.y, a.z, b.x, b.y,
                  b.z);
    EXPECT_NE(text.str().find(ends), std::string::npos) << text.str();
    // A session keeps it as a 3D length.
    const QString session = QString::fromStdString(test::outputDir()) + "/room-ruler.json";
    ASSERT_TRUE(window->saveSession(session));
    EXPECT_EQ(readSession(session.toStdString()).sliceViews.measurements, list);
    shot("ruler-in-table");
}

TEST_F(ReadingRoomGuiTest, StudyInformationListsTheGeHeadsAcquisition) {
    open(window.get(), StudyRequest{test::sharedData("ct/ge-head-tilt-gaps"), "", "", "", "", ""});
    const QString shown = studyInformationHtml(*window->study());
    QTextBrowser browser;  // as the dialog shows it
    browser.setHtml(shown);
    const QString text = browser.toPlainText();
    // dcmdump on the 28 files: Series Number 2 and no Series Description; Slice Thickness 4.0 in
    // 14 files and 7.0 in the other 14; Convolution Kernel STD+; KVP 120; X-Ray Tube Current
    // 180 in the 4 mm files and 160 in the 7 mm ones; Patient Position HFS.
    // The dialog's table reads as a key's line followed by its value's.
    auto value = [&](const QString& key) {
        const QStringList lines = text.split('\n');
        const qsizetype i = lines.indexOf(key);
        return i >= 0 && i + 1 < lines.size() ? lines[i + 1].toStdString() : std::string("-");
    };
    EXPECT_EQ(value("Series"), "2 (no description in the file)") << text.toStdString();
    EXPECT_EQ(value("Slice thickness"), "4.00, 7.00 mm (differs between slices)");
    EXPECT_EQ(value("Kernel (Convolution Kernel)"), "STD+");
    EXPECT_EQ(value("kVp"), "120");
    EXPECT_EQ(value("mA (X-Ray Tube Current)"), "160, 180 mA (differs between slices)");
    EXPECT_EQ(value("Patient position"), "HFS");
    EXPECT_EQ(value("Orientation"), "as the file gives it");
    // The reconstruction notices: the tilt corrected, the uneven slices and the wide gap.
    EXPECT_TRUE(text.contains("Reconstructed, not as read"));
    EXPECT_TRUE(text.contains("gantry tilt of 18.5 degrees corrected"));
    EXPECT_TRUE(
        text.contains("slices farther apart than the usual 4.00 mm between 19.4 and "
                      "110.4 mm along the slice normal"));
    const StudyInfo& s = window->study()->volume.study;
    EXPECT_EQ(s.seriesNumber, 2);
    EXPECT_EQ(s.sliceThicknessesMm, (std::vector<double>{4, 7}));
    EXPECT_EQ(s.tubeCurrentsMa, (std::vector<double>{160, 180}));
}

TEST_F(ReadingRoomGuiTest, StatusFieldsKeepTheirTextWholeAt1366x768) {
    window->resize(1366, 768);
    QTest::qWait(50);
    openAbdomen();
    const bool gl = window->viewport()->graphicsError().isEmpty();
    if (gl) {
        ASSERT_TRUE(
            QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    }
    auto fields = window->statusBar()->findChildren<StatusField*>();
    ASSERT_EQ(fields.size(), 3);
    auto check = [&](const char* when) {
        QTest::qWait(60);
        for (const StatusField* f : fields) {
            const int need = f->fontMetrics().horizontalAdvance(f->text());
            EXPECT_LE(need, f->contentsRect().width())
                << when << ": " << f->objectName().toStdString() << " \"" << f->text().toStdString()
                << "\" needs " << need << " px, has " << f->contentsRect().width();
            EXPECT_FALSE(f->isElided()) << when << ": " << f->objectName().toStdString();
        }
    };
    window->statusBar()->showMessage("Loaded the abdomen sample (512 x 512 x 20)", 20000);
    SliceView* ax = view(SliceOrientation::Axial);
    hover(ax, QPointF(ax->width() / 2.0, ax->height() / 2.0));
    check("a slice's readout");
    if (gl) {
        Viewport* v = window->viewport();
        hover(v, QPointF(v->width() / 2.0, v->height() / 2.0));
        ASSERT_TRUE(QTest::qWaitFor(
            [&] { return !window->findChild<StatusField*>("cursorReadout")->text().isEmpty(); },
            kWaitMs));
        check("the 3D view's readout");
    }
    shot("status-1366");
}

TEST_F(ReadingRoomGuiTest, ALungWindowOnTheChestWithOutlinedText) {
    open(window.get(),
         StudyRequest{"", "", test::sharedData("volumes/lidc-chest-8bit.mha"), "", "", ""});
    layoutByShortcut(Qt::Key_3);  // one large axial slice
    SliceView* ax = view(SliceOrientation::Axial);
    // The lung preset on this 8-bit CT (not HU) leaves the whole chest bright: the hardest
    // background for white text.
    window->sliceDock()->choosePreset(2);
    EXPECT_EQ(ax->window(), 1500);
    hover(ax, QPointF(ax->width() / 2.0, ax->height() / 2.0));
    QTest::qWait(50);
    const QImage im = ax->grab().toImage();
    im.save(QString::fromStdString(test::outputDir() + "/room-lung-outlined-text.png"));
    // Over the bright field each text has both its light glyphs and their dark outline.
    for (const QRectF& r : ax->textRects()) {
        int light = 0, dark = 0;
        const QRect px = r.toAlignedRect().intersected(QRect(QPoint(), im.size()));
        for (int y = px.top(); y <= px.bottom(); ++y)
            for (int x = px.left(); x <= px.right(); ++x) {
                const int g = qGray(im.pixel(x, y));
                light += g > 150;
                dark += g < 60;
            }
        EXPECT_GT(light, 5);
        EXPECT_GT(dark, 5);
    }
    checkTexts(ax);
}

}  // namespace
}  // namespace clearview::app
