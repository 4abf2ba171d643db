// The window's archive (docs/CLI.md, Archives) under Xvfb, against Debian's Orthanc on loopback
// (tests/support/Orthanc.h) holding the shared 28-slice Philips series: File > Archive...'s node
// editor, Echo, a search shown as patient > study > series, Retrieve into the study store with a
// progress bar (the study opens with the geometry the folder gives), the Secondary Capture and a
// Segment Editor segment as DICOM-SEG sent back into that study (checked through Orthanc's REST
// API), Cancel mid-retrieve storing nothing,
// and a stopped archive giving a dialog that names it. Without Orthanc: the nodes file, the
// store's import and the series browser listing the store; a hostile DICOMweb service
// (tests/support/HostileServer.h) whose error messages and values carry markup: every string
// the dialog shows is plain text, no file is loaded for an <img>, the URL's password is masked.
//
// CLEARVIEW_SHOTS=DIR saves screenshots of the dialog, the progress bar and the store there.
#include <gtest/gtest.h>

#include <QApplication>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFile>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QProgressBar>
#include <QProgressDialog>
#include <QPushButton>
#include <QSemaphore>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTabWidget>
#include <QTableWidget>
#include <QTest>
#include <QToolButton>
#include <QTreeWidget>

#include <sys/inotify.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "GuiTestMain.h"
#include "app/gui/ArchiveDialog.h"
#include "app/gui/ArchiveNodes.h"
#include "app/gui/ArchiveTransfers.h"
#include "app/gui/MainWindow.h"
#include "app/gui/NodeEditor.h"
#include "app/gui/SegmentEditor.h"
#include "app/gui/SeriesBrowser.h"
#include "app/gui/Viewport.h"
#include "io/net/StudyStore.h"
#include "support/Files.h"
#include "support/HostileServer.h"
#include "support/ImageCompare.h"
#include "support/Orthanc.h"

namespace clearview::app {
namespace {

namespace fs = std::filesystem;

std::string philips() {
    return test::sharedData("ct/philips-phantom-5mm");
}

void shot(QWidget* w, const char* name) {
    if (const char* dir = std::getenv("CLEARVIEW_SHOTS"))
        w->grab().save(QString("%1/%2.png").arg(dir, name));
}

using test::filesUnder;

// The visible message box that is a child of `parent`, if any.
QMessageBox* messageBox(QWidget* parent) {
    for (QMessageBox* b : parent->findChildren<QMessageBox*>())
        if (b->isVisible())
            return b;
    return nullptr;
}

// Skips the test when Orthanc is not installed, fails it when it does not start.
#define ORTHANC_OR_SKIP()                              \
    do {                                               \
        if (!startOrthanc()) {                         \
            if (!orthanc->skipReason().empty())        \
                GTEST_SKIP() << orthanc->skipReason(); \
            FAIL() << orthanc->problem();              \
        }                                              \
    } while (false)

class ArchiveGuiTest : public ::testing::Test {
  protected:
    // One Orthanc for the program; each test runs in a process of its own (gtest_discover_tests).
    static inline std::unique_ptr<test::Orthanc> orthanc;
    static inline fs::path dir;
    static inline Study folder;  // the series as loading the folder gives it

    static void SetUpTestSuite() {
        dir = fs::temp_directory_path() / ("cv-archive-gui-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        if (test::haveSharedData())
            folder = loadStudy(StudyRequest{philips(), "", "", "", "", ""});
    }
    static void TearDownTestSuite() {
        orthanc.reset();
        fs::remove_all(dir);
    }

    void SetUp() override {
        REQUIRE_SHARED_DATA();
        store = dir / ("store-" + std::to_string(count++));
        setenv("CLEARVIEW_STORE", store.c_str(), 1);
        QFile::remove(archiveNodesFile());
    }
    void TearDown() override {
        window.reset();
        QFile::remove(archiveNodesFile());
    }

    // Starts Orthanc with the series (once); false (the test skipped or failed) when it cannot.
    bool startOrthanc() {
        if (!orthanc) {
            orthanc = std::make_unique<test::Orthanc>((dir / "orthanc").string());
            if (orthanc->skipReason().empty() && orthanc->problem().empty())
                for (const auto& f : fs::directory_iterator(philips())) {
                    const std::string bytes = test::slurp(f.path().string());
                    if (bytes.substr(0, 512).find("1.2.840.10008.1.3.10") == std::string::npos)
                        orthanc->upload(f.path().string());  // not the folder's DICOMDIR
                }
        }
        return orthanc->skipReason().empty() && orthanc->problem().empty();
    }

    ArchiveNode node() const {
        ArchiveNode n;
        n.name = "Test PACS";
        n.aet = orthanc->aet();
        n.host = "127.0.0.1";
        n.port = orthanc->dicomPort();
        n.timeoutSeconds = 10;
        return n;
    }

    ArchiveDialog* openDialog() {
        window = std::make_unique<MainWindow>();
        window->resize(1000, 700);
        window->show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(window.get()));
        ArchiveDialog* d = window->showArchiveDialog();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(d));
        return d;
    }

    // Search by Patient ID; the number of studies found (-1: failed).
    static int search(ArchiveDialog* d, const QString& patientId) {
        QSignalSpy searched(d, &ArchiveDialog::searched);
        d->patientId->setText(patientId);
        QTest::mouseClick(d->searchButton, Qt::LeftButton);
        if (!QTest::qWaitFor([&] { return searched.count() > 0; }, 30000))
            return -2;
        return searched.front().front().toInt();
    }

    static QTreeWidgetItem* studyItem(ArchiveDialog* d) {
        QTreeWidget* t = d->results;
        if (t->topLevelItemCount() != 1 || t->topLevelItem(0)->childCount() != 1)
            return nullptr;
        return t->topLevelItem(0)->child(0);
    }

    // Add... in the dialog: the node editor, once it shows.
    static NodeEditor* addNode(ArchiveDialog* d) {
        QTest::mouseClick(d->addButton, Qt::LeftButton);
        NodeEditor* e = nullptr;
        if (!QTest::qWaitFor([&] { return (e = d->findChild<NodeEditor*>()) && e->isVisible(); },
                             kWaitMs))
            return nullptr;
        return e;
    }
    static void pressOk(NodeEditor* e) {
        QTest::mouseClick(e->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok),
                          Qt::LeftButton);
    }
    // Echo: whether the archive answered.
    static bool echo(ArchiveDialog* d) {
        QSignalSpy echoed(d, &ArchiveDialog::echoed);
        QTest::mouseClick(d->echoButton, Qt::LeftButton);
        return QTest::qWaitFor([&] { return echoed.count() > 0; }, 30000) &&
               echoed.front().front().toBool();
    }
    // The shared series among the study's.
    static QTreeWidgetItem* seriesItem(QTreeWidgetItem* study) {
        for (int i = 0; i < study->childCount(); ++i)
            if (study->child(i)->toolTip(0).toStdString() == folder.volume.study.seriesUid)
                return study->child(i);
        return nullptr;
    }
    // The view exported as a Secondary Capture and sent to the node; its SOP Instance UID.
    std::string sendCapture(const char* file, const QString& node) {
        QSignalSpy sent(window->archiveSender(), &ArchiveSender::sent);
        const QString sc = QString::fromStdString((dir / file).string());
        if (!window->exportAndSendSecondaryCapture(sc, node) ||
            !QTest::qWaitFor([&] { return sent.count() > 0; }, 30000))
            return {};
        return sent.front().front().toString().toStdString();
    }

    fs::path store;
    static inline int count = 0;
    std::unique_ptr<MainWindow> window;
};

TEST_F(ArchiveGuiTest, FindRetrieveOpenAndSendTheCaptureBackIntoTheStudy) {
    ORTHANC_OR_SKIP();
    ArchiveDialog* d = openDialog();

    // The node, as a user enters it; a wrong AE title is refused with the reason, the dialog open.
    NodeEditor* e = addNode(d);
    ASSERT_NE(e, nullptr);
    e->name->setText("Test PACS");
    e->aet->setText("BAD\\AET");
    e->host->setText("127.0.0.1");
    e->port->setValue(orthanc->dicomPort());
    e->timeout->setValue(10);
    shot(e, "node-editor");
    pressOk(e);
    EXPECT_TRUE(e->isVisible());
    EXPECT_TRUE(e->problem->text().contains("is no AE title")) << e->problem->text().toStdString();
    e->aet->setText(QString::fromStdString(orthanc->aet()));
    pressOk(e);
    ASSERT_TRUE(QTest::qWaitFor([&] { return d->nodes().size() == 1; }, 5000));
    const ArchiveNodeList kept = loadArchiveNodes();  // kept for the next run
    ASSERT_EQ(kept.nodes.size(), 1u) << kept.problem.toStdString();
    EXPECT_EQ(kept.nodes[0].address(), orthanc->dicomNode());
    EXPECT_TRUE(kept.problem.isEmpty());

    // Echo.
    EXPECT_TRUE(echo(d)) << d->status->text().toStdString();
    EXPECT_TRUE(d->echoResult->text().contains("answered"));

    // Search: patient > study > series, with dates, descriptions and counts.
    EXPECT_EQ(search(d, "NOBODY"), 0);
    EXPECT_EQ(d->results->topLevelItemCount(), 0);
    ASSERT_EQ(search(d, "PLASTIC"), 1) << d->status->text().toStdString();
    QTreeWidgetItem* study = studyItem(d);
    ASSERT_NE(study, nullptr);
    EXPECT_EQ(d->results->topLevelItem(0)->text(1), "PLASTIC");
    EXPECT_EQ(study->text(2), "2015-02-06");
    EXPECT_EQ(study->text(4), "CT");
    EXPECT_EQ(study->text(6), "");  // not in the store
    QTreeWidgetItem* series = seriesItem(study);
    ASSERT_NE(series, nullptr);
    EXPECT_EQ(series->text(1), "201");
    EXPECT_EQ(series->text(3), "STD BRAIN 5MM");
    EXPECT_EQ(series->text(5), "28");
    shot(d, "archive-dialog-results");

    // Retrieve the study: the progress bar counts the instances, the study opens.
    std::vector<int> values;
    QObject::connect(d->progress, &QProgressBar::valueChanged, d,
                     [&](int v) { values.push_back(v); });
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    d->results->setCurrentItem(study);
    EXPECT_EQ(d->retrieveButton->text(), "&Retrieve");
    QTest::mouseClick(d->retrieveButton, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return loaded.count() > 0 || messageBox(d) || messageBox(window.get()); }, kWaitMs))
        << d->status->text().toStdString() << window->lastError().toStdString();
    ASSERT_EQ(loaded.count(), 1) << window->lastError().toStdString();
    const Grid& got = window->study()->volume.grid;
    const Grid& want = folder.volume.grid;
    EXPECT_EQ(got.dims, want.dims);
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(got.spacing[a], want.spacing[a], 1e-6);
        EXPECT_NEAR(got.origin[a], want.origin[a], 1e-6);
    }
    EXPECT_EQ(window->study()->volume.study.studyUid, folder.volume.study.studyUid);
    EXPECT_EQ(window->study()->volume.voxels, folder.volume.voxels);
    EXPECT_TRUE(
        fs::path(window->study()->volume.study.sourcePath).string().rfind(store.string(), 0) == 0)
        << window->study()->volume.study.sourcePath;
    EXPECT_GE(values.size(), 2u);
    EXPECT_EQ(d->progress->value(), 28);
    EXPECT_TRUE(d->status->text().contains("retrieved 28 instances"))
        << d->status->text().toStdString();
    EXPECT_EQ(study->text(6), "in store");
    EXPECT_EQ(series->text(6), "in store");
    EXPECT_EQ(io::net::StudyStore(store.string()).counts().files, 28);
    shot(d, "archive-dialog-in-store");
    shot(window.get(), "window-retrieved-study");

    // Again: opened from the store, nothing fetched.
    EXPECT_EQ(d->retrieveButton->text(), "&Open from Store");
    QTest::mouseClick(d->retrieveButton, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 1; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_TRUE(d->status->text().contains("nothing fetched")) << d->status->text().toStdString();

    // The Secondary Capture, sent back into the same study.
    if (!window->viewport()->graphicsError().isEmpty())
        GTEST_SKIP() << "no OpenGL 4.5 for the Secondary Capture: "
                     << window->viewport()->graphicsError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    const std::size_t before = orthanc->instancesOfStudy(folder.volume.study.studyUid);
    EXPECT_EQ(before, 28u);
    const std::string uid = sendCapture("capture.dcm", "Test PACS");
    ASSERT_FALSE(uid.empty()) << window->lastError().toStdString();
    EXPECT_EQ(orthanc->instancesOfStudy(folder.volume.study.studyUid), before + 1);
    const std::string id = orthanc->studyId(folder.volume.study.studyUid);
    const test::HttpReply r =
        test::http(orthanc->httpPort(), "GET", "/studies/" + id + "/instances?expand");
    EXPECT_NE(r.body.find(uid), std::string::npos) << uid;

    // A segment made in the Segment Editor, sent into the same study as a DICOM Segmentation.
    window->findChild<QWidget*>("segmentEditorDock")->raise();
    SegmentEditor* editor = window->segmentEditor();
    editor->nameEdit->setText("dense");
    QTest::mouseClick(editor->newButton, Qt::LeftButton);
    QTest::mouseClick(editor->toolButtons.at(SegmentEditor::Tool::Threshold), Qt::LeftButton);
    editor->thresholdLoBox->setValue(200);
    QTest::mouseClick(editor->applyButton, Qt::LeftButton);
    ASSERT_GT(editor->segmentValue(), 0) << editor->message().toStdString();
    QSignalSpy sentSeg(window->archiveSender(), &ArchiveSender::sent);
    ASSERT_TRUE(window->exportSegmentation(
        QString::fromStdString((dir / "segmentation.dcm").string()), "Test PACS"))
        << window->lastError().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return sentSeg.count() > 0; }, 30000))
        << window->lastError().toStdString();
    EXPECT_EQ(orthanc->instancesOfStudy(folder.volume.study.studyUid), before + 2);
    const test::HttpReply listed =
        test::http(orthanc->httpPort(), "GET", "/studies/" + id + "/series?expand");
    EXPECT_NE(listed.body.find("\"SEG\""), std::string::npos) << listed.body;
}

TEST_F(ArchiveGuiTest, ADicomWebServiceFindsRetrievesASeriesAndStoresTheCapture) {
    ORTHANC_OR_SKIP();
    ArchiveDialog* d = openDialog();
    NodeEditor* e = addNode(d);
    ASSERT_NE(e, nullptr);
    e->name->setText("Test DICOMweb");
    e->kind->setCurrentIndex(1);
    EXPECT_FALSE(e->host->isVisible());  // what DICOM asks for is not asked
    EXPECT_TRUE(e->url->isVisible());
    e->url->setText("ftp://127.0.0.1/dicom-web");
    pressOk(e);
    EXPECT_TRUE(e->isVisible());
    EXPECT_TRUE(e->problem->text().startsWith("URL")) << e->problem->text().toStdString();
    e->url->setText(QString::fromStdString(orthanc->dicomWebUrl()));
    pressOk(e);
    ASSERT_TRUE(QTest::qWaitFor([&] { return d->nodes().size() == 1; }, 5000));
    EXPECT_EQ(loadArchiveNodes().nodes.at(0).url, orthanc->dicomWebUrl());

    EXPECT_TRUE(echo(d)) << d->status->text().toStdString();

    ASSERT_EQ(search(d, "PLASTIC"), 1) << d->status->text().toStdString();
    QTreeWidgetItem* study = studyItem(d);
    ASSERT_NE(study, nullptr);
    QTreeWidgetItem* series = seriesItem(study);
    ASSERT_NE(series, nullptr);
    EXPECT_EQ(series->text(5), "28");

    // One series: WADO-RS into the store, opened as that series of the study.
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    d->results->setCurrentItem(series);
    QTest::mouseClick(d->retrieveButton, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0 || messageBox(d); }, kWaitMs))
        << d->status->text().toStdString();
    ASSERT_EQ(loaded.count(), 1) << window->lastError().toStdString();
    EXPECT_TRUE(d->status->text().contains("WADO-RS")) << d->status->text().toStdString();
    EXPECT_EQ(window->study()->volume.grid.dims, folder.volume.grid.dims);
    EXPECT_EQ(window->study()->volume.voxels, folder.volume.voxels);
    EXPECT_EQ(window->study()->volume.study.seriesUid, folder.volume.study.seriesUid);
    EXPECT_EQ(series->text(6), "in store");
    EXPECT_EQ(study->text(6), "");  // the series, not the whole study

    if (!window->viewport()->graphicsError().isEmpty())
        GTEST_SKIP() << "no OpenGL 4.5 for the Secondary Capture";
    ASSERT_TRUE(QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    const std::size_t before = orthanc->instancesOfStudy(folder.volume.study.studyUid);
    ASSERT_FALSE(sendCapture("capture-web.dcm", "Test DICOMweb").empty())
        << window->lastError().toStdString();
    EXPECT_EQ(orthanc->instancesOfStudy(folder.volume.study.studyUid), before + 1);
}

TEST_F(ArchiveGuiTest, CancelMidRetrieveLeavesTheStoreWithoutTheStudy) {
    ORTHANC_OR_SKIP();
    saveArchiveNodes({node()});
    ArchiveDialog* d = openDialog();
    ASSERT_EQ(search(d, "PLASTIC"), 1) << d->status->text().toStdString();
    d->results->setCurrentItem(studyItem(d));

    // The worker is held after its first instance until Cancel has been pressed, so that the
    // retrieve cannot finish first.
    QSemaphore gate;
    std::atomic<bool> held{false};
    QObject::connect(
        d, &ArchiveDialog::instanceStored, d,
        [&](int done, int) {
            if (done == 1) {
                held = true;
                gate.tryAcquire(1, 30000);
            }
        },
        Qt::DirectConnection);
    QSignalSpy ended(d, &ArchiveDialog::retrieveEnded);
    QTest::mouseClick(d->retrieveButton, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return held.load(); }, 30000))
        << d->status->text().toStdString();
    ASSERT_TRUE(QTest::qWaitFor([&] { return d->progress->value() == 1; }, 5000));
    EXPECT_TRUE(d->cancelButton->isEnabled());
    // (28, and the Secondary Capture and the Segmentation when the first test ran in this
    // process and sent them.)
    const QString ofAll =
        QString("1 of %1").arg(orthanc->instancesOfStudy(folder.volume.study.studyUid));
    EXPECT_TRUE(d->status->text().contains(ofAll)) << d->status->text().toStdString();
    shot(d, "archive-dialog-progress");
    QTest::mouseClick(d->cancelButton, Qt::LeftButton);
    gate.release();
    ASSERT_TRUE(QTest::qWaitFor([&] { return ended.count() > 0; }, 30000));
    EXPECT_FALSE(ended.front().front().toBool());
    EXPECT_FALSE(d->progress->isTextVisible());
    EXPECT_TRUE(d->status->text().contains("nothing was stored"))
        << d->status->text().toStdString();
    EXPECT_EQ(messageBox(d), nullptr);
    const io::net::StudyStore s(store.string());
    EXPECT_FALSE(s.find(folder.volume.study.studyUid));
    EXPECT_EQ(s.counts().files, 0);
    EXPECT_EQ(filesUnder(store / "studies"), 0);
    EXPECT_EQ(filesUnder(store / "incoming"), 0);
    EXPECT_EQ(window->study(), nullptr);
    EXPECT_EQ(studyItem(d)->text(6), "");
}

TEST_F(ArchiveGuiTest, AStoppedArchiveGivesADialogNamingIt) {
    ORTHANC_OR_SKIP();
    saveArchiveNodes({node()});
    orthanc->stop();
    ArchiveDialog* d = openDialog();
    for (QPushButton* button : {d->echoButton, d->searchButton}) {
        QTest::mouseClick(button, Qt::LeftButton);
        QMessageBox* box = nullptr;
        ASSERT_TRUE(QTest::qWaitFor([&] { return (box = messageBox(d)) != nullptr; }, 30000))
            << button->text().toStdString();
        EXPECT_TRUE(box->text().contains(QString::fromStdString(orthanc->dicomNode())))
            << box->text().toStdString();
        EXPECT_TRUE(box->text().contains("Test PACS")) << box->text().toStdString();
        if (button == d->echoButton)
            shot(box, "archive-stopped-echo-error");
        box->close();
        ASSERT_TRUE(
            QTest::qWaitFor([&] { return !d->isBusy() && messageBox(d) == nullptr; }, kWaitMs));
        EXPECT_TRUE(button->isEnabled());
    }
    EXPECT_EQ(d->results->topLevelItemCount(), 0);
}

// Every label under `w` (its message boxes included) shows plain text; the first that does not.
std::string richLabel(QWidget* w) {
    for (QLabel* l : w->findChildren<QLabel*>())
        if (!l->text().isEmpty() && l->textFormat() != Qt::PlainText)
            return l->objectName().toStdString() + ": " + l->text().toStdString();
    return {};
}

// A hostile DICOMweb service whose errors and values are HTML (an <img> of a local PNG, watched
// with inotify), and a node whose name is HTML and whose URL has a password: the node list, the
// echo's and the search's message boxes, the status and the results show it all as text, mask
// the password, and nothing opens the PNG.
TEST_F(ArchiveGuiTest, ArchiveTextIsShownAsPlainTextAndLoadsNoFile) {
    const fs::path png = dir / "probe.png";
    QImage(8, 8, QImage::Format_RGB32).save(QString::fromStdString(png.string()));
    const std::string img = "<img src=\"" + png.string() + "\"> <b>bold</b>";
    std::atomic<bool> answer{false};
    const test::HostileServer web([&](const test::HttpRequest& r, test::Responder& out) {
        if (!answer) {
            out.send(test::httpAnswer(400, "Bad Request", "application/json",
                                      "{\"Message\": \"" + test::jsonEscaped(img) + "\"}"));
        } else if (r.target.find("/series?") != std::string::npos) {
            out.send(test::dicomJsonAnswer("[" + test::seriesItem("1.2.3.4", 1, 1) + "]"));
        } else {
            out.send(test::dicomJsonAnswer(
                "[" +
                test::studyItem(
                    "1.2.3", "P1",
                    test::attribute("00081030", "LO", "\"" + test::jsonEscaped(img) + "\"")) +
                "]"));
        }
    });
    const int watch = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    ASSERT_GE(watch, 0);
    ASSERT_GE(::inotify_add_watch(watch, png.c_str(), IN_OPEN | IN_ACCESS), 0);

    ArchiveNode n;
    n.name = "<b>Hostile</b> <img src=\"" + png.string() + "\">";
    n.kind = ArchiveNode::Kind::DicomWeb;
    n.url = web.url("alice:s3cret");
    n.timeoutSeconds = 5;
    saveArchiveNodes({n});
    ArchiveDialog* d = openDialog();
    ASSERT_EQ(d->nodeList()->count(), 1);
    const QString listed = d->nodeList()->item(0)->text();
    EXPECT_TRUE(listed.contains("alice:***@")) << listed.toStdString();
    EXPECT_FALSE(listed.contains("s3cret")) << listed.toStdString();
    EXPECT_TRUE(listed.startsWith("<b>Hostile</b>")) << listed.toStdString();

    for (QPushButton* button : {d->echoButton, d->searchButton}) {
        SCOPED_TRACE(button->text().toStdString());
        QTest::mouseClick(button, Qt::LeftButton);
        QMessageBox* box = nullptr;
        ASSERT_TRUE(QTest::qWaitFor([&] { return (box = messageBox(d)) != nullptr; }, 30000));
        ASSERT_TRUE(QTest::qWaitFor([&] { return !d->isBusy(); }, kWaitMs));
        EXPECT_EQ(box->textFormat(), Qt::PlainText);
        EXPECT_TRUE(box->text().contains(QString::fromStdString(img))) << box->text().toStdString();
        EXPECT_TRUE(box->text().contains("alice:***@")) << box->text().toStdString();
        for (QWidget* w : {static_cast<QWidget*>(d), static_cast<QWidget*>(box)}) {
            EXPECT_EQ(richLabel(w), "");
            const QString all = box->text() + d->status->text() + d->echoResult->text();
            EXPECT_FALSE(all.contains("s3cret")) << all.toStdString();
        }
        shot(box, "archive-hostile-error");
        box->close();
        ASSERT_TRUE(QTest::qWaitFor([&] { return messageBox(d) == nullptr; }, kWaitMs));
    }
    answer = true;
    ASSERT_EQ(search(d, "P*"), 1) << d->status->text().toStdString();
    QTreeWidgetItem* study = studyItem(d);
    ASSERT_NE(study, nullptr);
    EXPECT_EQ(study->text(3), QString::fromStdString(img));
    EXPECT_EQ(richLabel(d), "");
    EXPECT_TRUE(d->status->text().contains("1 study")) << d->status->text().toStdString();
    QTest::qWait(300);  // anything Qt would load, loaded
    char events[4096];
    EXPECT_LE(::read(watch, events, sizeof events), 0) << "the <img> made Qt open " << png;
    ::close(watch);
}

TEST_F(ArchiveGuiTest, ABadNodesFileIsADialogNamingIt) {
    QFile f(archiveNodesFile());
    fs::create_directories(fs::path(archiveNodesFile().toStdString()).parent_path());
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(R"({"nodes": [{"name": "Good", "kind": "dicom", "aet": "PACS", "host": "10.0.0.5",
                "port": 104}, {"name": "Bad", "kind": "dicom", "aet": "PACS", "host": "h",
                "port": 70000}, {"name": "Web", "kind": "dicomweb", "url": "ftp://x"}]})");
    f.close();
    ArchiveDialog* d = openDialog();
    QMessageBox* box = nullptr;
    ASSERT_TRUE(QTest::qWaitFor([&] { return (box = messageBox(d)) != nullptr; }, 5000));
    EXPECT_TRUE(box->text().contains(archiveNodesFile())) << box->text().toStdString();
    EXPECT_TRUE(box->text().contains("node 2 (Bad)")) << box->text().toStdString();
    EXPECT_TRUE(box->text().contains("node 3 (Web)")) << box->text().toStdString();
    ASSERT_EQ(d->nodes().size(), 1u);
    EXPECT_EQ(d->nodes()[0].name, "Good");

    f.open(QIODevice::WriteOnly);
    f.write("{\"nodes\": [");
    f.close();
    const ArchiveNodeList broken = loadArchiveNodes();
    EXPECT_TRUE(broken.nodes.empty());
    EXPECT_TRUE(broken.problem.contains("not JSON")) << broken.problem.toStdString();
}

TEST_F(ArchiveGuiTest, ImportFolderIntoStoreAndTheSeriesBrowserListsIt) {
    window = std::make_unique<MainWindow>();
    window->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window.get()));
    const int folderFiles = filesUnder(philips());
    window->importFolderIntoStore(QString::fromStdString(philips()));
    ASSERT_NE(window->storeImporter(), nullptr);
    ASSERT_TRUE(QTest::qWaitFor(
        [&] { return window->storeBrowser() && window->storeBrowser()->isVisible(); }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_EQ(filesUnder(philips()), folderFiles);  // only read
    SeriesBrowser* b = window->storeBrowser();
    QTableWidget* t = b->storeTable();
    ASSERT_EQ(t->rowCount(), 1);
    EXPECT_EQ(t->item(0, 1)->text(), "PLASTIC");
    EXPECT_EQ(t->item(0, 4)->text(), "201");
    EXPECT_EQ(t->item(0, 5)->text(), "STD BRAIN 5MM");
    EXPECT_EQ(t->item(0, 7)->text(), "28");
    EXPECT_EQ(t->item(0, 8)->text(), "whole study");
    shot(b, "series-browser-store");

    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    t->selectRow(0);
    b->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Open)->click();
    ASSERT_TRUE(QTest::qWaitFor([&] { return loaded.count() > 0; }, kWaitMs))
        << window->lastError().toStdString();
    EXPECT_EQ(window->study()->volume.grid.dims, folder.volume.grid.dims);
    EXPECT_EQ(window->study()->volume.voxels, folder.volume.voxels);

    // Imported again: nothing twice.
    window->importFolderIntoStore(QString::fromStdString(philips()));
    ASSERT_TRUE(QTest::qWaitFor([&] { return !window->storeImporter()->isRunning(); }, kWaitMs));
    EXPECT_EQ(io::net::StudyStore(store.string()).counts().files, 28);

    // A folder's own series browser lists the store beside the folder.
    SeriesBrowser both(QString::fromStdString(philips()), io::scanDicomFolder(philips()), nullptr,
                       store.string());
    EXPECT_EQ(both.tabs()->count(), 2);
    both.tabs()->setCurrentIndex(1);
    shot(&both, "series-browser-folder-and-store");
    EXPECT_EQ(both.storeTable()->rowCount(), 1);
    EXPECT_EQ(both.table()->rowCount(), 1);
}

}  // namespace
}  // namespace clearview::app
