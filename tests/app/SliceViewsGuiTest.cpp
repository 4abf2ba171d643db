// The slice views for reading in the real window under Xvfb: layouts and splitters,
// zoom and pan to the pixel, the HU under the cursor against the file read here with ITK, a
// length, an angle, ellipse and polygon ROIs against counts done here voxel by voxel, all kept in
// a session that reopens them, and the oblique slice through the focus point. Each test saves
// what the window shows in the build's test output (slices-*.png).
#include <gtest/gtest.h>

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkNiftiImageIO.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QMenu>
#include <QMouseEvent>
#include <QPushButton>
#include <QSlider>
#include <QSplitter>
#include <QTableWidget>
#include <QTest>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include "GuiTestMain.h"
#include "app/common/Session.h"
#include "app/common/SliceImage.h"
#include "app/gui/MainWindow.h"
#include "app/gui/MeasurementStore.h"
#include "app/gui/SliceDock.h"
#include "app/gui/SliceView.h"
#include "app/gui/Viewport.h"
#include "core/Error.h"
#include "render/Camera.h"
#include "support/ImageCompare.h"

namespace clearview::app {
namespace {

using CtImage = itk::Image<float, 3>;

const std::string kAbdomenCt = std::string(CLEARVIEW_SAMPLE_DIR) + "/abdomen/ct.nii.gz";

// The abdomen sample's CT as ITK reads it, without ClearView's readers.
CtImage::Pointer readCt() {
    auto reader = itk::ImageFileReader<CtImage>::New();
    reader->SetImageIO(itk::NiftiImageIO::New());
    reader->SetFileName(kAbdomenCt);
    reader->Update();
    return reader->GetOutput();
}

Vec3 lpsOf(const CtImage* image, itk::Index<3> idx) {
    CtImage::PointType p;
    image->TransformIndexToPhysicalPoint(idx, p);
    return {p[0], p[1], p[2]};
}

// The voxel nearest an LPS point (ITK's rounding), false outside.
bool voxelAt(const CtImage* image, Vec3 lps, itk::Index<3>& idx) {
    CtImage::PointType p;
    p[0] = lps.x;
    p[1] = lps.y;
    p[2] = lps.z;
    return image->TransformPhysicalPointToIndex(p, idx);
}

void mouse(QWidget* w, QEvent::Type type, QPointF at, Qt::MouseButton button, Qt::MouseButtons held,
           Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QMouseEvent e(type, at, w->mapToGlobal(at), button, held, mods);
    QApplication::sendEvent(w, &e);
}

void dragBy(QWidget* w, Qt::MouseButton button, QPointF from, QPointF to,
            Qt::KeyboardModifiers mods = Qt::NoModifier) {
    mouse(w, QEvent::MouseButtonPress, from, button, button, mods);
    mouse(w, QEvent::MouseMove, (from + to) / 2, Qt::NoButton, button, mods);
    mouse(w, QEvent::MouseMove, to, Qt::NoButton, button, mods);
    mouse(w, QEvent::MouseButtonRelease, to, button, Qt::NoButton, mods);
}

void click(QWidget* w, QPointF at) {
    mouse(w, QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton);
    mouse(w, QEvent::MouseButtonRelease, at, Qt::LeftButton, Qt::NoButton);
}

void wheel(QWidget* w, QPointF at, int delta, Qt::KeyboardModifiers mods) {
    QWheelEvent e(at, w->mapToGlobal(at), QPoint(), QPoint(0, delta), Qt::NoButton, mods,
                  Qt::NoScrollPhase, false);
    QApplication::sendEvent(w, &e);
}

// Where a widget's mouse position must be for the view to take `lps` (the inverse of
// SliceView::lpsAtMouse, pixel centres at +0.5).
QPointF mouseAt(const SliceView* v, Vec3 lps) {
    const auto p = v->plane().pixelOf(lps);
    return {p[0] + 0.5, p[1] + 0.5};
}

class SliceViewsGuiTest : public ::testing::Test {
  protected:
    void SetUp() override {
        window = std::make_unique<MainWindow>();
        window->resize(1600, 1200);
        window->show();
        ASSERT_TRUE(QTest::qWaitForWindowExposed(window.get()));
    }

    void open(const StudyRequest& r, MainWindow* w = nullptr) {
        w = w ? w : window.get();
        int loaded = 0;
        QObject::connect(w, &MainWindow::studyLoaded, w, [&] { ++loaded; });
        w->openStudy(r);
        ASSERT_TRUE(QTest::qWaitFor([&] { return loaded > 0; }, kWaitMs))
            << w->lastError().toStdString();
        QTest::qWait(50);
    }
    void openAbdomen() { open(StudyRequest{"", "", "", "", "", "abdomen"}); }

    // The View > Layout entry with this shortcut, as a user picks it.
    void layoutByShortcut(int key) {
        for (QAction* a : window->findChildren<QAction*>())
            if (a->shortcut() == QKeySequence(Qt::CTRL | key)) {
                a->trigger();
                QTest::qWait(60);  // the splitters lay the views out
                return;
            }
        ADD_FAILURE() << "no action has the shortcut Ctrl+" << char(key);
    }
    void tool(SliceTool t) {
        QAction* a = window->sliceDock()->toolActions()[std::size_t(t)];
        ASSERT_FALSE(a->shortcut().isEmpty());
        a->trigger();
    }
    void shot(const std::string& name) {
        QTest::qWait(30);
        window->grab().save(QString::fromStdString(test::outputDir() + "/slices-" + name + ".png"));
    }
    SliceView* view(SliceOrientation o) const { return window->sliceDock()->view(o); }
    // The 3D view turned off its axes (35 degrees round, 20 up) with a focus point off the
    // volume's centre, as the oblique view's tests start; returns the settings set.
    render::ViewSettings turnedWithAFocusPoint() {
        render::ViewSettings s = window->viewport()->settings();
        s.camera.azimuthDeg = 35;
        s.camera.elevationDeg = 20;
        s.hasFocusPoint = true;
        s.focusPoint = window->study()->volume.grid.centerLps() + Vec3{12, -7, 9};
        window->viewport()->setSettings(s);
        return s;
    }
    const std::vector<Measurement>& measurements() const {
        return window->sliceDock()->measurements()->list();
    }

    std::unique_ptr<MainWindow> window;
};

TEST_F(SliceViewsGuiTest, LayoutsSwitchAndEachViewResizes) {
    openAbdomen();
    SliceDock* dock = window->sliceDock();
    QWidget* threeD = window->viewport();
    SliceView *ax = view(SliceOrientation::Axial), *cor = view(SliceOrientation::Coronal),
              *sag = view(SliceOrientation::Sagittal), *obl = view(SliceOrientation::Oblique);
    // 3D + three slices: the 3D view above a strip of three.
    EXPECT_TRUE(threeD->isVisible());
    EXPECT_TRUE(ax->isVisible() && cor->isVisible() && sag->isVisible());
    EXPECT_FALSE(obl->isVisible());
    EXPECT_GT(threeD->height(), ax->height());
    EXPECT_EQ(ax->mapTo(dock, QPoint()).y(), sag->mapTo(dock, QPoint()).y());
    const QSize strip = ax->size();
    shot("abdomen-3d-and-slices");

    layoutByShortcut(Qt::Key_2);  // 2x2
    EXPECT_EQ(dock->sliceLayout(), SliceLayout::TwoByTwo);
    EXPECT_FALSE(threeD->isVisible());
    EXPECT_TRUE(ax->isVisible() && cor->isVisible() && sag->isVisible() && obl->isVisible());
    EXPECT_EQ(ax->mapTo(dock, QPoint()).y(), cor->mapTo(dock, QPoint()).y());
    EXPECT_GT(sag->mapTo(dock, QPoint()).y(), ax->mapTo(dock, QPoint()).y() + ax->height() / 2);
    EXPECT_GT(ax->width() * ax->height(), 2 * strip.width() * strip.height())
        << "the 2x2 views are larger than the strip's";
    EXPECT_FALSE(ax->image().isNull()) << "drawn once shown";
    EXPECT_FALSE(obl->image().isNull());
    shot("abdomen-2x2");

    // Each view resizable: the splitter between the rows dragged 80 px up.
    auto* rows = dock->findChild<QSplitter*>("sliceSplitter");
    ASSERT_TRUE(rows);
    const int h0 = ax->height();
    QWidget* handle = rows->handle(1);
    const QPoint mid(handle->width() / 2, handle->height() / 2);
    QTest::mousePress(handle, Qt::LeftButton, {}, mid);
    mouse(handle, QEvent::MouseMove, mid - QPoint(0, 80), Qt::NoButton, Qt::LeftButton);
    QTest::mouseRelease(handle, Qt::LeftButton, {}, mid - QPoint(0, 80));
    QTest::qWait(30);
    EXPECT_NEAR(ax->height(), h0 - 80, 3) << "the top row gave 80 px to the bottom one";

    layoutByShortcut(Qt::Key_3);  // one large axial slice
    EXPECT_EQ(dock->sliceLayout(), SliceLayout::Single);
    EXPECT_TRUE(ax->isVisible());
    EXPECT_FALSE(cor->isVisible() || sag->isVisible() || obl->isVisible() || threeD->isVisible());
    EXPECT_GT(ax->width(), dock->width() * 95 / 100);
    EXPECT_GT(ax->height(), dock->height() * 85 / 100);
    shot("abdomen-single-axial");
    layoutByShortcut(Qt::Key_5);
    EXPECT_TRUE(sag->isVisible());
    EXPECT_FALSE(ax->isVisible());
    EXPECT_EQ(dock->singleView(), SliceOrientation::Sagittal);
    layoutByShortcut(Qt::Key_1);
    EXPECT_TRUE(threeD->isVisible() && ax->isVisible());
    EXPECT_NEAR(ax->height(), strip.height(), 3) << "back to the strip";
}

// Pixels carrying a label's tint (the grey of the CT has r = g = b).
int tinted(const QImage& im) {
    int n = 0;
    for (int y = 0; y < im.height(); ++y)
        for (int x = 0; x < im.width(); ++x) {
            const QColor c = im.pixelColor(x, y);
            n += std::abs(c.red() - c.green()) > 8 || std::abs(c.green() - c.blue()) > 8;
        }
    return n;
}

TEST_F(SliceViewsGuiTest, LabelOverlayOpacityAndOutline) {
    openAbdomen();
    layoutByShortcut(Qt::Key_3);
    SliceView* v = view(SliceOrientation::Axial);
    auto* opacity = window->findChild<QSlider*>("overlayOpacity");
    auto* outline = window->findChild<QCheckBox*>("overlayOutline");
    ASSERT_TRUE(opacity && outline);
    const int filled = tinted(v->image());
    EXPECT_GT(filled, 10000) << "the organs tinted at the default 40 %";
    opacity->setValue(0);
    EXPECT_EQ(tinted(v->image()), 0) << "no overlay at 0 %";
    opacity->setValue(100);
    outline->setChecked(true);
    const int borders = tinted(v->image());
    EXPECT_GT(borders, 500);
    EXPECT_LT(borders, filled / 3) << "only the segments' borders";
    EXPECT_EQ(window->sliceDock()->state().overlayOpacity, 1.0);
    EXPECT_TRUE(window->sliceDock()->state().overlayOutline);
    shot("abdomen-outline");
}

TEST_F(SliceViewsGuiTest, ZoomAndPanMoveTheMappingExactly) {
    openAbdomen();
    layoutByShortcut(Qt::Key_3);
    SliceView* v = view(SliceOrientation::Axial);
    const Grid& g = window->study()->volume.grid;
    const double mm = v->plane().mmPerPixel;  // at zoom 1
    const QPointF p(v->width() / 2 + 37, v->height() / 2 - 21);
    const Vec3 atP = v->lpsAtMouse(p);

    wheel(v, p, 120, Qt::ControlModifier);  // one notch of Ctrl+wheel: 1.2 times
    EXPECT_DOUBLE_EQ(v->zoom(), 1.2);
    EXPECT_LT(length(v->lpsAtMouse(p) - atP), 1e-9) << "the point under the cursor stays";
    // 60 px to the right lies 60 x mm / 1.2 further to the patient's left (+x), 45 px down
    // as far posterior (+y): the voxel nearest there is what the readout gives.
    const Vec3 expected = atP + Vec3{60 * mm / 1.2, 45 * mm / 1.2, 0};
    const SliceReadout r = v->readoutAt(p + QPointF(60, 45));
    const Vec3 idx = g.lpsToIndex(expected);
    EXPECT_EQ(r.voxel[0], std::lround(idx.x));
    EXPECT_EQ(r.voxel[1], std::lround(idx.y));
    EXPECT_EQ(r.voxel[2], std::lround(idx.z));
    EXPECT_LT(length(r.lps - expected), 1e-9);
    // Plain wheel steps slices, not zoom.
    const int slice = r.slice.index;
    wheel(v, p, 120, Qt::NoModifier);
    EXPECT_DOUBLE_EQ(v->zoom(), 1.2);
    EXPECT_EQ(v->readoutAt(p).slice.index, slice + 1);
    wheel(v, p, -120, Qt::NoModifier);
    EXPECT_EQ(v->readoutAt(p).slice.index, slice);
    wheel(v, p, 120 * 5, Qt::ControlModifier);
    shot("abdomen-zoomed");

    // Middle drag: the point under the mouse moves with it.
    const Vec3 grabbed = v->lpsAtMouse(p);
    dragBy(v, Qt::MiddleButton, p, p + QPointF(30, 12));
    EXPECT_LT(length(v->lpsAtMouse(p + QPointF(30, 12)) - grabbed), 1e-9);
    // Shift+left drag too, and it does not move the focus point.
    const Vec3 focus = window->viewport()->settings().focusPoint;
    const Vec3 grabbed2 = v->lpsAtMouse(p);
    dragBy(v, Qt::LeftButton, p, p + QPointF(-50, 20), Qt::ShiftModifier);
    EXPECT_LT(length(v->lpsAtMouse(p + QPointF(-50, 20)) - grabbed2), 1e-9);
    EXPECT_EQ(window->viewport()->settings().focusPoint, focus);
    shot("abdomen-zoomed-panned");
    // Double click: back to the whole slice.
    mouse(v, QEvent::MouseButtonDblClick, p, Qt::LeftButton, Qt::LeftButton);
    EXPECT_EQ(v->zoom(), 1);
    EXPECT_EQ(v->panRightMm(), 0);
    EXPECT_NEAR(v->plane().mmPerPixel, mm, 1e-12);
}

TEST_F(SliceViewsGuiTest, TheHuUnderTheCursorIsTheFilesValue) {
    openAbdomen();
    layoutByShortcut(Qt::Key_3);
    SliceView* v = view(SliceOrientation::Axial);
    const CtImage::Pointer ct = readCt();
    auto* status = window->findChild<QLabel*>("cursorReadout");
    ASSERT_TRUE(status);
    int inside = 0, bone = 0, air = 0;
    // A 23 x 23 grid over the view: fine enough to land on bone and air whatever room the docks
    // leave the view.
    for (int gy = 1; gy < 24; ++gy)
        for (int gx = 1; gx < 24; ++gx) {
            const QPointF at(v->width() * gx / 24.0 + 0.3, v->height() * gy / 24.0 + 0.7);
            mouse(v, QEvent::MouseMove, at, Qt::NoButton, Qt::NoButton);
            const SliceReadout r = v->readoutAt(at);
            itk::Index<3> idx;
            const bool in = voxelAt(ct.GetPointer(), r.lps, idx);
            ASSERT_EQ(r.inside, in) << "at " << at.x() << ", " << at.y();
            if (!in)
                continue;
            ++inside;
            const float hu = ct->GetPixel(idx);
            EXPECT_EQ(r.hu, std::lround(hu));
            EXPECT_EQ(r.voxel[0], idx[0]);
            EXPECT_EQ(r.voxel[1], idx[1]);
            EXPECT_EQ(r.voxel[2], idx[2]);
            bone += hu > 300;  // white in the soft-tissue window, yet read as it is
            air += hu < -900;  // black
            const QString text = status->text();
            EXPECT_TRUE(text.contains(QString("HU %1 ").arg(std::lround(hu))))
                << text.toStdString();
            EXPECT_TRUE(text.contains(QString("slice %1/%2")
                                          .arg(idx[2] + 1)
                                          .arg(ct->GetLargestPossibleRegion().GetSize()[2])))
                << text.toStdString();
        }
    EXPECT_GT(inside, 60);
    EXPECT_GT(bone, 0);
    EXPECT_GT(air, 0);
}

TEST_F(SliceViewsGuiTest, ALengthAndAnAngleOverKnownVoxels) {
    openAbdomen();
    layoutByShortcut(Qt::Key_3);
    SliceView* v = view(SliceOrientation::Axial);
    const CtImage::Pointer ct = readCt();
    const long k = v->readoutAt({10, 10}).slice.index;
    const itk::Index<3> a{{20, 50, k}}, b{{100, 50, k}};
    const Vec3 la = lpsOf(ct, a), lb = lpsOf(ct, b);
    const double spacing = ct->GetSpacing()[0];

    tool(SliceTool::Length);
    dragBy(v, Qt::LeftButton, mouseAt(v, la), mouseAt(v, lb));
    ASSERT_EQ(measurements().size(), 1u);
    EXPECT_EQ(measurements()[0].kind, MeasurementKind::Length);
    EXPECT_NEAR(lengthMm(measurements()[0]), length(lb - la), spacing) << "within a voxel";
    EXPECT_NEAR(lengthMm(measurements()[0]), 80 * spacing, spacing);

    tool(SliceTool::Angle);  // a right angle, its vertex at voxel (90, 30)
    const Vec3 e1 = lpsOf(ct, itk::Index<3>{{30, 30, k}}),
               e2 = lpsOf(ct, itk::Index<3>{{90, 80, k}});
    const Vec3 vertex = lpsOf(ct, itk::Index<3>{{90, 30, k}});
    click(v, mouseAt(v, e1));
    click(v, mouseAt(v, vertex));
    click(v, mouseAt(v, e2));
    ASSERT_EQ(measurements().size(), 2u);
    const Vec3 u = e1 - vertex, w = e2 - vertex;
    const double expected = std::acos(dot(u, w) / (length(u) * length(w))) * 180 / M_PI;
    EXPECT_NEAR(angleDeg(measurements()[1]), expected, 0.5);
    EXPECT_NEAR(angleDeg(measurements()[1]), 90, 0.5);
    // Listed with their figures.
    auto* table = window->findChild<QTableWidget*>("measurementTable");
    ASSERT_TRUE(table);
    ASSERT_EQ(table->rowCount(), 2);
    EXPECT_EQ(table->item(0, 3)->text().toStdString(),
              figuresText(measurements()[0], window->study()->volume));
    EXPECT_TRUE(table->item(1, 3)->text().endsWith(QChar(0xb0)));
    // Moved by its handle: the far end dragged 20 voxels further, the length follows.
    tool(SliceTool::Navigate);
    const Vec3 further = lpsOf(ct, itk::Index<3>{{120, 50, k}});
    dragBy(v, Qt::LeftButton, mouseAt(v, lb), mouseAt(v, further));
    EXPECT_NEAR(lengthMm(measurements()[0]), 100 * spacing, spacing);
    // Selected and deleted with the Delete key.
    EXPECT_EQ(window->sliceDock()->measurements()->selected(), 0);
    v->setFocus();
    QTest::keyClick(v, Qt::Key_Delete);
    ASSERT_EQ(measurements().size(), 1u);
    EXPECT_EQ(measurements()[0].kind, MeasurementKind::Angle);
}

TEST_F(SliceViewsGuiTest, RoiFiguresAgainstAVoxelCount) {
    openAbdomen();
    layoutByShortcut(Qt::Key_3);
    SliceView* v = view(SliceOrientation::Axial);
    const CtImage::Pointer ct = readCt();
    const double mm = v->plane().mmPerPixel;
    const QPointF c1(v->width() / 2 - 200, v->height() / 2 - 120);
    const QPointF c2(v->width() / 2 + 100, v->height() / 2 + 80);
    tool(SliceTool::Ellipse);
    dragBy(v, Qt::LeftButton, c1, c2);
    ASSERT_EQ(measurements().size(), 1u);
    const Measurement e = measurements()[0];
    ASSERT_EQ(e.kind, MeasurementKind::Ellipse);
    const Vec3 centre = e.points[0], a = e.points[1] - centre, b = e.points[2] - centre;
    EXPECT_NEAR(length(a), (c2.x() - c1.x()) / 2 * mm, 1e-6) << "half the drag across";
    EXPECT_NEAR(length(b), (c2.y() - c1.y()) / 2 * mm, 1e-6) << "half the drag down";

    // Here: every voxel of the slice through the centre, its centre inside the ellipse or not.
    itk::Index<3> ci;
    ASSERT_TRUE(voxelAt(ct, centre, ci));
    const auto size = ct->GetLargestPossibleRegion().GetSize();
    std::size_t n = 0;
    double sum = 0, sum2 = 0;
    for (long j = 0; j < long(size[1]); ++j)
        for (long i = 0; i < long(size[0]); ++i) {
            const itk::Index<3> idx{{i, j, ci[2]}};
            const Vec3 d = lpsOf(ct, idx) - centre;
            const double x = dot(d, a) / dot(a, a), y = dot(d, b) / dot(b, b);
            if (x * x + y * y > 1 + 1e-9)
                continue;
            const double hu = ct->GetPixel(idx);
            ++n;
            sum += hu;
            sum2 += hu * hu;
        }
    const RoiStats s = roiStats(e, window->study()->volume);
    ASSERT_GT(n, 100u);
    EXPECT_EQ(s.voxels, n);
    EXPECT_NEAR(s.meanHu, sum / n, 1e-6);
    EXPECT_NEAR(s.sdHu, std::sqrt(sum2 / n - (sum / n) * (sum / n)), 1e-6);
    EXPECT_NEAR(s.areaMm2, M_PI * length(a) * length(b), 1e-6);
    EXPECT_NEAR(s.voxelAreaMm2, s.areaMm2, s.areaMm2 * 0.05) << "the voxels cover the shape";

    // A polygon ROI: a rectangle of four clicks, closed by a double click on the last.
    tool(SliceTool::Polygon);
    const QPointF q0(v->width() / 2 + 150, v->height() / 2 - 30), q2 = q0 + QPointF(160, 120);
    click(v, q0);
    click(v, QPointF(q2.x(), q0.y()));
    click(v, q2);
    mouse(v, QEvent::MouseButtonPress, QPointF(q0.x(), q2.y()), Qt::LeftButton, Qt::LeftButton);
    mouse(v, QEvent::MouseButtonRelease, QPointF(q0.x(), q2.y()), Qt::LeftButton, Qt::NoButton);
    mouse(v, QEvent::MouseButtonDblClick, QPointF(q0.x(), q2.y()), Qt::LeftButton, Qt::LeftButton);
    ASSERT_EQ(measurements().size(), 2u);
    const Measurement poly = measurements()[1];
    ASSERT_EQ(poly.points.size(), 4u);
    // Its voxels: those whose centres lie between the corners' x and y (an axial rectangle).
    const Vec3 lo = v->lpsAtMouse(q0), hi = v->lpsAtMouse(q2);
    std::size_t inRect = 0;
    for (long j = 0; j < long(size[1]); ++j)
        for (long i = 0; i < long(size[0]); ++i) {
            const Vec3 p = lpsOf(ct, itk::Index<3>{{i, j, ci[2]}});
            inRect += p.x > std::min(lo.x, hi.x) && p.x < std::max(lo.x, hi.x) &&
                      p.y > std::min(lo.y, hi.y) && p.y < std::max(lo.y, hi.y);
        }
    EXPECT_EQ(roiStats(poly, window->study()->volume).voxels, inRect);
    EXPECT_GT(inRect, 100u);
    EXPECT_NEAR(areaMm2(poly), 160 * mm * 120 * mm, 1e-6);
    // Drawn with their figures: the view shows the ROIs' text (yellow or the selected cyan).
    shot("abdomen-roi");
}

TEST_F(SliceViewsGuiTest, MeasurementsSurviveTheSession) {
    openAbdomen();
    layoutByShortcut(Qt::Key_2);
    SliceView* ax = view(SliceOrientation::Axial);
    SliceView* cor = view(SliceOrientation::Coronal);
    tool(SliceTool::Length);
    dragBy(ax, Qt::LeftButton, QPointF(80, 90), QPointF(260, 170));
    dragBy(cor, Qt::LeftButton, QPointF(100, 60), QPointF(120, 220));
    tool(SliceTool::Ellipse);
    dragBy(ax, Qt::LeftButton, QPointF(200, 200), QPointF(280, 260));
    tool(SliceTool::Angle);
    for (QPointF p : {QPointF(150, 150), QPointF(190, 110), QPointF(240, 150)})
        click(cor, p);
    ASSERT_EQ(measurements().size(), 4u);
    window->sliceDock()->setOverlay(0.7, true);
    shot("abdomen-2x2-measurements");
    const std::vector<Measurement> saved = measurements();
    const QString path = QString::fromStdString(test::outputDir()) + "/slices-session.json";
    ASSERT_TRUE(window->saveSession(path)) << window->lastError().toStdString();
    // The slice view with its measurements exported, their figures beside it.
    const QString png = QString::fromStdString(test::outputDir()) + "/slices-export.png";
    ASSERT_TRUE(window->exportSliceView(png, ax)) << window->lastError().toStdString();
    EXPECT_EQ(QImage(png).size(), ax->size());
    std::ifstream csv(test::outputDir() + "/slices-export.csv");
    std::stringstream rows;
    rows << csv.rdbuf();
    const std::string text = rows.str();
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5) << text;
    EXPECT_NE(text.find("ellipse,axial"), std::string::npos) << text;
    // The CLI's reading of the file (the same code) has them as well.
    EXPECT_EQ(readSession(path.toStdString()).sliceViews.measurements, saved);

    MainWindow other;
    other.resize(window->size());
    other.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&other));
    int loaded = 0;
    QObject::connect(&other, &MainWindow::studyLoaded, &other, [&] { ++loaded; });
    other.openSession(path);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded > 0; }, kWaitMs))
        << other.lastError().toStdString();
    QTest::qWait(50);
    SliceDock* dock = other.sliceDock();
    EXPECT_EQ(dock->measurements()->list(), saved) << "the same points, planes and kinds";
    EXPECT_EQ(dock->sliceLayout(), SliceLayout::TwoByTwo);
    EXPECT_EQ(dock->state().overlayOpacity, 0.7);
    EXPECT_TRUE(dock->state().overlayOutline);
    for (std::size_t i = 0; i < saved.size(); ++i)
        EXPECT_EQ(figuresText(dock->measurements()->list()[i], other.study()->volume),
                  figuresText(saved[i], window->study()->volume));
    // Shown where they were drawn: the axial view holds the first length on its plane.
    EXPECT_TRUE(
        liesOn(saved[0], dock->view(SliceOrientation::Axial)->plane(), other.study()->volume.grid));
    // Another study starts without them.
    open(StudyRequest{"", "", "", "", "", "head"}, &other);
    EXPECT_TRUE(dock->measurements()->list().empty());
}

TEST_F(SliceViewsGuiTest, TheObliqueSlicePassesThroughTheFocusPoint) {
    openAbdomen();
    layoutByShortcut(Qt::Key_2);
    SliceView* obl = view(SliceOrientation::Oblique);
    const Grid& g = window->study()->volume.grid;
    render::ViewSettings s = turnedWithAFocusPoint();
    auto check = [&](const render::ViewSettings& now) {
        const SlicePlane p = obl->plane();
        const render::CameraFrame cam = render::makeCamera(now.camera, g, 100, 100);
        EXPECT_NEAR(dot(p.normal, cam.forward), 1, 1e-9) << "across the direction of view";
        EXPECT_NEAR(dot(p.right, cam.right), 1, 1e-9);
        EXPECT_NEAR(dot(now.focusPoint - p.centre, p.normal), 0, 1e-9) << "through the focus";
        const SliceReadout r = obl->readoutAt(mouseAt(obl, now.focusPoint));
        EXPECT_LT(length(r.lps - now.focusPoint), 1e-9);
        EXPECT_EQ(r.slice.axis, -1);
        EXPECT_TRUE(obl->readoutText(r).contains("oblique"));
    };
    check(s);
    shot("abdomen-oblique");
    const QImage before = obl->image();
    s.camera.azimuthDeg = 80;  // the camera turns: the plane follows
    window->viewport()->setSettings(s);
    check(s);
    EXPECT_NE(obl->image(), before);
    // A click in the axial view moves the focus point: the oblique plane goes through it.
    click(view(SliceOrientation::Axial), QPointF(150, 140));
    const render::ViewSettings clicked = window->viewport()->settings();
    EXPECT_GT(length(clicked.focusPoint - s.focusPoint), 1);
    check(clicked);
}

TEST_F(SliceViewsGuiTest, TheObliqueHandlesTiltAFreePlane) {
    openAbdomen();
    layoutByShortcut(Qt::Key_2);
    SliceView* obl = view(SliceOrientation::Oblique);
    const Grid& g = window->study()->volume.grid;
    render::ViewSettings s = turnedWithAFocusPoint();
    QAction* follow = window->sliceDock()->findChild<QAction*>("obliqueFollow3D");
    ASSERT_NE(follow, nullptr);
    EXPECT_FALSE(follow->isEnabled()) << "nothing to follow again while it follows";
    const QList<QMenu*> menus = window->findChildren<QMenu*>();
    EXPECT_TRUE(std::any_of(menus.begin(), menus.end(), [&](QMenu* m) {
        return m->actions().contains(follow);
    })) << "in the View menu too";
    const SlicePlane facing = obl->plane();
    const QImage before = obl->image();
    constexpr double kDeg = 180 / 3.14159265358979323846;
    auto degrees = [&](Vec3 a, Vec3 b) {
        return std::acos(std::clamp(dot(a, b), -1.0, 1.0)) * kDeg;
    };

    // The right handle pulled 40 px toward the centre: 20 degrees about the plane's down axis,
    // its right side toward the reader.
    const QPointF right = obl->obliqueHandles()[1];
    dragBy(obl, Qt::LeftButton, right, right + QPointF(-40, 0));
    const SlicePlane tilted = obl->plane();
    EXPECT_NEAR(degrees(facing.normal, tilted.normal), 40 * SliceView::kTiltDegPerPx, 1);
    const Vec3 axis = normalize(cross(facing.normal, tilted.normal));
    EXPECT_GT(dot(axis, facing.down), std::cos(1 / kDeg)) << "about the in-plane vertical axis";
    EXPECT_NEAR(dot(tilted.down, facing.down), 1, 1e-9);
    EXPECT_LT(dot(tilted.right, facing.normal), -0.3) << "its right side toward the reader";
    EXPECT_NEAR(dot(s.focusPoint - tilted.centre, tilted.normal), 0, 1e-9) << "through the focus";
    EXPECT_NE(obl->image(), before);
    EXPECT_TRUE(obl->headerText().startsWith("Oblique (free)")) << obl->headerText().toStdString();
    EXPECT_TRUE(follow->isEnabled());
    // The letters come from the tilted plane's own axes: the right edge names the patient side
    // its right axis runs toward most (LPS: +x left, +y posterior, +z superior).
    {
        int a = 0;
        for (int i = 1; i < 3; ++i)
            if (std::abs(tilted.right[i]) > std::abs(tilted.right[a]))
                a = i;
        const char* sides[3][2] = {{"R", "L"}, {"A", "P"}, {"I", "S"}};
        const std::string side = sides[a][tilted.right[a] > 0 ? 1 : 0];
        EXPECT_NE(tilted.edgeLetters()[1].find(side), std::string::npos)
            << tilted.edgeLetters()[1] << " for right " << tilted.right.x << ", " << tilted.right.y
            << ", " << tilted.right.z;
    }

    // The bottom handle pulled 20 px up: 10 degrees about the plane's right axis.
    const QPointF bottom = obl->obliqueHandles()[3];
    dragBy(obl, Qt::LeftButton, bottom, bottom + QPointF(0, -20));
    const SlicePlane tilted2 = obl->plane();
    EXPECT_NEAR(degrees(tilted.normal, tilted2.normal), 20 * SliceView::kTiltDegPerPx, 1);
    EXPECT_NEAR(dot(tilted2.right, tilted.right), 1, 1e-9) << "about the in-plane horizontal axis";
    // Shift+drag turns it within itself: the normal stays, right turns by the angle swept round
    // the focus point (the anatomy follows the mouse).
    const QPointF centre = mouseAt(obl, s.focusPoint), from = obl->obliqueHandles()[1];
    const QPointF to = from + QPointF(0, 60);
    const double swept = (std::atan2(to.y() - centre.y(), to.x() - centre.x()) -
                          std::atan2(from.y() - centre.y(), from.x() - centre.x())) *
                         kDeg;
    dragBy(obl, Qt::LeftButton, from, to, Qt::ShiftModifier);
    const SlicePlane turnedIn = obl->plane();
    EXPECT_NEAR(dot(turnedIn.normal, tilted2.normal), 1, 1e-9);
    EXPECT_NEAR(degrees(turnedIn.right, tilted2.right), std::abs(swept), 1);
    EXPECT_GT(dot(cross(turnedIn.right, tilted2.right), tilted2.normal) * swept, 0)
        << "turned against the sweep";
    shot("abdomen-oblique-free");

    // The 3D camera turns: the free plane stays as it is.
    s.camera.azimuthDeg = 80;
    window->viewport()->setSettings(s);
    EXPECT_EQ(obl->plane().normal, turnedIn.normal);
    EXPECT_EQ(obl->plane().right, turnedIn.right);

    // Kept in the session and restored by another window.
    const QString path = QString::fromStdString(test::outputDir()) + "/slices-oblique-free.json";
    ASSERT_TRUE(window->saveSession(path)) << window->lastError().toStdString();
    ASSERT_TRUE(readSession(path.toStdString()).sliceViews.obliqueFree);
    {
        // A bad value is refused naming its key; without the keys the plane faces the 3D view.
        std::ifstream in(path.toStdString());
        const nlohmann::json saved = nlohmann::json::parse(in);
        auto refusal = [&](const char* key, nlohmann::json value) -> std::string {
            nlohmann::json j = saved;
            j["slice_views"][key] = value;
            try {
                sessionFromJson(j, "edited.json");
            } catch (const InputError& e) {
                return e.what();
            }
            return "accepted";
        };
        EXPECT_NE(refusal("oblique_normal", {0, 0, 2}).find("\"slice_views.oblique_normal\""),
                  std::string::npos);
        EXPECT_NE(refusal("oblique_right", {0, 0, "x"}).find("slice_views.oblique_right"),
                  std::string::npos);
        const Vec3 n = turnedIn.normal;
        EXPECT_NE(refusal("oblique_right", {n.x, n.y, n.z}).find("perpendicular"),
                  std::string::npos);
        nlohmann::json old = saved;
        old["slice_views"].erase("oblique_right");
        EXPECT_THROW(sessionFromJson(old, "half.json"), InputError) << "both axes or neither";
        old["slice_views"].erase("oblique_normal");
        EXPECT_FALSE(sessionFromJson(old, "old.json").sliceViews.obliqueFree);
    }
    {
        MainWindow other;
        other.resize(window->size());
        other.show();
        ASSERT_TRUE(QTest::qWaitForWindowExposed(&other));
        int loaded = 0;
        QObject::connect(&other, &MainWindow::studyLoaded, &other, [&] { ++loaded; });
        other.openSession(path);
        ASSERT_TRUE(QTest::qWaitFor([&] { return loaded > 0; }, kWaitMs))
            << other.lastError().toStdString();
        QTest::qWait(50);
        const SlicePlane restored = other.sliceDock()->view(SliceOrientation::Oblique)->plane();
        EXPECT_LT(length(restored.normal - turnedIn.normal), 1e-12);
        EXPECT_LT(length(restored.right - turnedIn.right), 1e-12);
        EXPECT_TRUE(other.sliceDock()
                        ->view(SliceOrientation::Oblique)
                        ->headerText()
                        .startsWith("Oblique (free)"));
    }

    // "Follow 3D View": across the camera's direction again, and following it.
    follow->trigger();
    const render::CameraFrame cam = render::makeCamera(s.camera, g, 100, 100);
    EXPECT_NEAR(dot(obl->plane().normal, cam.forward), 1, 1e-9);
    EXPECT_NEAR(dot(obl->plane().right, cam.right), 1, 1e-9);
    EXPECT_FALSE(obl->headerText().contains("free"));
    EXPECT_FALSE(follow->isEnabled());
    EXPECT_FALSE(window->sliceDock()->state().obliqueFree);
    // Free again, then a double click on a handle follows the camera too.
    const QPointF top = obl->obliqueHandles()[2];
    dragBy(obl, Qt::LeftButton, top, top + QPointF(0, 16));
    EXPECT_NEAR(degrees(obl->plane().normal, cam.forward), 16 * SliceView::kTiltDegPerPx, 1);
    const QPointF again = obl->obliqueHandles()[2];
    QTest::mouseDClick(obl, Qt::LeftButton, Qt::NoModifier, again.toPoint());
    EXPECT_NEAR(dot(obl->plane().normal, cam.forward), 1, 1e-9);
    EXPECT_FALSE(obl->freeOblique());
}

TEST_F(SliceViewsGuiTest, TheGeHeadReadsInEveryLayout) {
    REQUIRE_SHARED_DATA();
    open(StudyRequest{test::sharedData("ct/ge-head-tilt-gaps"), "", "", "", "", ""});
    const Grid& g = window->study()->volume.grid;
    SliceView* ax = view(SliceOrientation::Axial);
    EXPECT_EQ(ax->readoutAt({ax->width() / 2.0, ax->height() / 2.0}).slice.count, g.dims[2]);
    shot("gehead-3d-and-slices");
    layoutByShortcut(Qt::Key_2);
    window->sliceDock()->choosePreset(3);  // brain 80/40
    tool(SliceTool::Length);
    const QPointF c(ax->width() / 2.0, ax->height() / 2.0);
    dragBy(ax, Qt::LeftButton, c - QPointF(120, 0), c + QPointF(120, 0));
    ASSERT_EQ(measurements().size(), 1u);
    EXPECT_NEAR(lengthMm(measurements()[0]), 240 * ax->plane().mmPerPixel, 1e-6);
    shot("gehead-2x2-length");
    layoutByShortcut(Qt::Key_4);  // one large coronal
    SliceView* cor = view(SliceOrientation::Coronal);
    wheel(cor, QPointF(cor->width() / 2.0, cor->height() / 2.0), 240, Qt::ControlModifier);
    EXPECT_NEAR(cor->zoom(), 1.44, 1e-12);
    shot("gehead-coronal-zoomed");
}

// A 20 mm MIP set with the controls above the views, as a reader sets it: the axial view shows
// what the common reslicer (the CLI's --slice) makes of the view's plane, pixel for pixel, with
// the bright vessels and bone of the slices about it; its header says so, and the session keeps it.
TEST_F(SliceViewsGuiTest, ASlabMipInTheAxialViewIsTheCommonReslicersMip) {
    openAbdomen();
    layoutByShortcut(Qt::Key_3);  // the axial view alone, large
    SliceView* ax = view(SliceOrientation::Axial);
    ASSERT_EQ(ax->devicePixelRatioF(), 1.0) << "the view's pixels are the plane's";
    window->findChild<QSlider*>("overlayOpacity")->setValue(0);  // the grey alone
    const QImage thin = ax->image().copy();
    auto* mm = window->findChild<QDoubleSpinBox*>("slabThickness");
    auto* mode = window->findChild<QComboBox*>("slabMode");
    ASSERT_TRUE(mm && mode);
    mode->setCurrentIndex(mode->findText("MIP"));
    mm->setValue(20);
    EXPECT_EQ(ax->slab(), (Slab{20, SlabMode::Mip}));
    EXPECT_EQ(view(SliceOrientation::Oblique)->slab(), (Slab{20, SlabMode::Mip}))
        << "every view, the oblique one too";
    EXPECT_TRUE(ax->headerText().contains("MIP 20 mm")) << ax->headerText().toStdString();
    const SlicePlane p = ax->plane();
    const SliceSamples samples = sampleSlice(window->study()->volume, p, Slab{20, SlabMode::Mip});
    const render::RgbaImage expected = sliceGreyImage(samples, ax->window(), ax->level());
    const QImage& shown = ax->image();
    ASSERT_EQ(shown.width(), expected.width);
    ASSERT_EQ(shown.height(), expected.height);
    int off = 0, brighter = 0;
    for (int y = 0; y < shown.height(); ++y)
        for (int x = 0; x < shown.width(); ++x) {
            const QRgb c = shown.pixel(x, y);
            off += std::abs(qRed(c) - expected.at(x, y)[0]) > 1;
            brighter += qRed(c) > qRed(thin.pixel(x, y)) + 10;
        }
    EXPECT_EQ(off, 0) << "the view's MIP is the common reslicer's";
    EXPECT_GT(brighter, 2000) << "the slab shows more than the slice";
    shot("abdomen-axial-mip-20mm");
    // MinIP darkens where the MIP brightened; back to off, the slice alone again.
    mode->setCurrentIndex(mode->findText("MinIP"));
    EXPECT_EQ(ax->slab().mode, SlabMode::MinIp);
    EXPECT_TRUE(ax->headerText().contains("MinIP 20 mm"));
    mode->setCurrentIndex(mode->findText("MIP"));
    // The session keeps it, and a session without it (older) shows the slices alone.
    const SliceViewState state = window->sliceDock()->state();
    EXPECT_EQ(state.slab, (Slab{20, SlabMode::Mip}));
    Session s;
    s.sliceViews = state;
    const Session back = sessionFromJson(sessionToJson(s), "the session");
    EXPECT_EQ(back.sliceViews.slab, (Slab{20, SlabMode::Mip}));
    nlohmann::json old = sessionToJson(s);
    old["slice_views"].erase("slab_mm");
    old["slice_views"].erase("slab_mode");
    EXPECT_EQ(sessionFromJson(old, "an older session").sliceViews.slab, Slab{});
    mm->setValue(0);
    EXPECT_FALSE(ax->slab().thick());
    EXPECT_EQ(ax->image(), thin) << "off: the slice alone again";
    SliceViewState mean = state;
    mean.slab = {12.5, SlabMode::Mean};
    window->sliceDock()->setState(mean);
    EXPECT_EQ(mm->value(), 12.5) << "the controls show the state set";
    EXPECT_EQ(mode->currentText(), "Mean");
    EXPECT_EQ(ax->slab(), (Slab{12.5, SlabMode::Mean}));
}

// Cine: the button and the frame rate above the views play the view clicked last through its
// slices, the 3D focus point with it, from the last slice back to the first, until stopped.
TEST_F(SliceViewsGuiTest, CinePlaysThroughTheSlicesAtItsFrameRate) {
    openAbdomen();
    SliceDock* dock = window->sliceDock();
    SliceView* ax = view(SliceOrientation::Axial);
    click(ax, QPointF(ax->width() / 2.0, ax->height() / 2.0));  // the view cine plays
    QTest::qWait(30);
    auto* play = window->findChild<QPushButton*>("cinePlay");
    auto* fps = window->findChild<QDoubleSpinBox*>("cineFps");
    ASSERT_TRUE(play && fps);
    auto slice = [&] { return ax->readoutAt({ax->width() / 2.0, ax->height() / 2.0}).slice; };
    const SliceIndex start = slice();
    ASSERT_GE(start.axis, 0);
    ASSERT_LT(start.index + 12, start.count);
    fps->setValue(10);
    EXPECT_EQ(dock->cineFps(), 10);
    QElapsedTimer clock;
    clock.start();
    play->click();
    EXPECT_TRUE(dock->cineRunning());
    EXPECT_EQ(play->text(), "Stop");
    // Each frame redraws the slices and the 3D view (slower under a loaded llvmpipe than 10 fps).
    EXPECT_TRUE(QTest::qWaitFor([&] { return slice().index - start.index >= 4; }, 10000))
        << "it advances";
    play->click();
    const qint64 ms = clock.elapsed();
    EXPECT_FALSE(dock->cineRunning());
    const int moved = slice().index - start.index;
    EXPECT_GE(ms, (moved - 1) * 100)
        << "never faster than its frame rate: " << moved << " slices in " << ms << " ms";
    EXPECT_NEAR(
        dot(window->viewport()->settings().focusPoint - ax->plane().centre, ax->plane().normal), 0,
        1e-6)
        << "the 3D focus point follows";
    QTest::qWait(200);
    EXPECT_EQ(slice().index - start.index, moved) << "stopped";
    // From the last slice the next frame is the first.
    while (slice().index < start.count - 1)
        ax->advanceSlice();
    ax->advanceSlice();
    EXPECT_EQ(slice().index, 0);
}

}  // namespace
}  // namespace clearview::app
