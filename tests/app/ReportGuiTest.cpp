// The window's report exports under Xvfb: a DICOM Secondary Capture at a chosen
// size with the annotations and header, annotated once over the whole tiled image; an orbit movie
// from File > Export Movie's code path, and its Cancel leaving no file; the export dialog.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QDialog>
#include <QDir>
#include <QFile>
#include <QProgressDialog>
#include <QSpinBox>
#include <QTest>
#include <QTimer>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "ExportWindowTest.h"
#include "GuiTestMain.h"
#include "app/common/Annotations.h"
#include "app/common/PngFile.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"
#include "render/Camera.h"
#include "support/DicomChecks.h"
#include "support/ImageCompare.h"
#include "support/MovieRead.h"

namespace clearview::app {
namespace {

class ReportGuiTest : public ExportWindowTest {};

TEST_F(ReportGuiTest, SecondaryCaptureAtAChosenSizeWithTheHeader) {
    const QString sc = dir + "/report.dcm", png = dir + "/plain.png";
    const AnnotationOptions all{true, true, false, true};
    ASSERT_TRUE(window->exportSecondaryCapture(sc, 1000, 750, all))
        << window->lastError().toStdString();
    DcmFileFormat f;
    ASSERT_TRUE(f.loadFile(sc.toStdString().c_str()).good());
    Uint16 rows = 0, columns = 0;
    f.getDataset()->findAndGetUint16(DCM_Rows, rows);
    f.getDataset()->findAndGetUint16(DCM_Columns, columns);
    EXPECT_EQ(rows, 750);
    EXPECT_EQ(columns, 1000);
    if (test::haveDciodvfy()) {
        const test::DciodvfyReport report = test::dciodvfy(sc.toStdString());
        EXPECT_TRUE(report.errors.empty()) << report.text;
    }
    // The same view exported plain (2 x 2 tiles), annotated here once over the whole image:
    // the capture's pixels, so the export annotates the whole image once, not tile by tile.
    ASSERT_TRUE(window->exportImage(png, 1000, 750, false, {false, false, false, false}));
    render::RgbaImage expected = readPng(png.toStdString());
    const render::ViewSettings& s = window->viewport()->settings();
    burnAnnotations(expected, render::makeCamera(s.camera, window->study()->volume.grid, 1000, 750),
                    s, window->study()->volume, all);
    const Uint8* pixels = nullptr;
    unsigned long count = 0;
    ASSERT_TRUE(f.getDataset()->findAndGetUint8Array(DCM_PixelData, pixels, &count).good());
    ASSERT_EQ(count, 1000ul * 750ul * 3ul);
    int differing = 0;
    for (std::size_t i = 0; i < 1000u * 750u; ++i)
        for (std::size_t c = 0; c < 3; ++c)
            differing += std::abs(int(pixels[3 * i + c]) - int(expected.pixels[4 * i + c])) > 2;
    EXPECT_LT(differing, 50) << "channels differing from the annotated still";
}

TEST_F(ReportGuiTest, MovieFromTheWindow) {
    watch(0);
    const QString path = dir + "/orbit.mp4";
    ASSERT_TRUE(window->exportMovie(path, 4, 240, 180, {true, true, false, false}))
        << window->lastError().toStdString();
    const test::MovieContents m = test::readMovie(path.toStdString());
    EXPECT_EQ(m.frames, 4);
    EXPECT_EQ(m.width, 240);
    EXPECT_EQ(m.height, 180);
    EXPECT_GE(values.size(), 4u) << "the bar moves frame by frame";
    EXPECT_TRUE(std::is_sorted(values.begin(), values.end()));
    EXPECT_FALSE(window->exportMovie(dir + "/odd.mp4", 4, 241, 180)) << "odd sizes refused";
    EXPECT_FALSE(QFile::exists(dir + "/odd.mp4"));
}

TEST_F(ReportGuiTest, MovieCancelLeavesNoFile) {
    watch(4);
    const QString path = dir + "/cancelled.mp4";
    EXPECT_FALSE(window->exportMovie(path, 300, 320, 240));
    EXPECT_FALSE(QFile::exists(path));
    EXPECT_TRUE(
        QDir(dir).entryList(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot).isEmpty())
        << "no temporary left: "
        << QDir(dir)
               .entryList(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot)
               .join(" ")
               .toStdString();
    ASSERT_GE(values.size(), 4u);
    EXPECT_LT(values.back(), 900) << "cancelled while the frames were rendered";
}

TEST_F(ReportGuiTest, ExportMovieDialogAsksFramesSizeAndAnnotations) {
    bool seen = false;
    QTimer::singleShot(300, window.get(), [&] {
        for (QDialog* d : window->findChildren<QDialog*>("exportDialog")) {
            seen = true;
            const auto spins = d->findChildren<QSpinBox*>();
            EXPECT_EQ(spins.size(), 3) << "width, height, frames";
            EXPECT_EQ(d->findChildren<QCheckBox*>().size(), 3)
                << "letters and scale bar, header, patient";
            const QString out =
                QString::fromStdString(test::outputDir()) + "/export-movie-dialog.png";
            d->grab().save(out);
            if (const char* shots = std::getenv("CLEARVIEW_SHOTS"))
                d->grab().save(QString(shots) + "/export-movie-dialog.png");
            d->reject();
        }
    });
    QAction* action = nullptr;
    for (QAction* a : window->findChildren<QAction*>())
        if (a->text() == "Export &Movie...")
            action = a;
    ASSERT_NE(action, nullptr) << "File > Export Movie...";
    action->trigger();
    EXPECT_TRUE(seen);
}

}  // namespace
}  // namespace clearview::app
