// The window's own files under attack (app/gui/ConfigFile.h): recent-studies.json and
// archive-nodes.json that are /dev/zero, a named pipe, 50 MB, or 100,000 bad nodes. The window
// opens and loads within seconds, never blocks on a pipe, and shows one dialog that fits the
// screen; the file is left as it was when it is no regular file.
#include <gtest/gtest.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QMessageBox>
#include <QScreen>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTest>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "GuiTestMain.h"
#include "ShownWindow.h"
#include "app/gui/ArchiveNodes.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace clearview::app {
namespace {

namespace fs = std::filesystem;

fs::path configFile(const char* name) {
    const fs::path d =
        QStandardPaths::writableLocation(QStandardPaths::GenericConfigLocation).toStdString() +
        "/ClearView";
    fs::create_directories(d);
    return d / name;
}

// What a hostile file is made of; made afresh at `path`.
enum class Hostile { DevZero, Fifo, FiftyMegabytes, NotJson };

void make(Hostile h, const fs::path& path) {
    std::error_code ec;
    fs::remove(path, ec);
    switch (h) {
        case Hostile::DevZero:
            fs::create_symlink("/dev/zero", path);
            break;
        case Hostile::Fifo:
            ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
            break;
        case Hostile::FiftyMegabytes: {
            std::ofstream f(path, std::ios::binary);
            f << "{\"studies\": [\"";
            const std::string block(1 << 20, 'x');
            for (int i = 0; i < 50; ++i)
                f << block;
            f << "\"]}";
            break;
        }
        case Hostile::NotJson:
            std::ofstream(path) << "{\"nodes\": [{\"name\": ";
            break;
    }
}

// What the message about it says.
const char* says(Hostile h) {
    switch (h) {
        case Hostile::DevZero:
            return "is a device";
        case Hostile::Fifo:
            return "is a named pipe";
        case Hostile::FiftyMegabytes:
            return "more than the 1 MB";
        case Hostile::NotJson:
            return "not JSON";
    }
    return "";
}

std::string nameOf(Hostile h) {
    switch (h) {
        case Hostile::DevZero:
            return "DevZero";
        case Hostile::Fifo:
            return "Fifo";
        case Hostile::FiftyMegabytes:
            return "FiftyMegabytes";
        case Hostile::NotJson:
            return "NotJson";
    }
    return "";
}

void PrintTo(Hostile h, std::ostream* os) {
    *os << nameOf(h);
}

// The message boxes on screen.
QList<QMessageBox*> shownBoxes() {
    QList<QMessageBox*> boxes;
    for (QWidget* w : QApplication::topLevelWidgets())
        if (auto* box = qobject_cast<QMessageBox*>(w); box && box->isVisible())
            boxes << box;
    return boxes;
}

void closeBoxes() {
    for (QMessageBox* box : shownBoxes())
        box->close();
}

// One box, whole on the screen, saying `part`; returns its text.
void expectOneBoxOnScreenSaying(const QString& part) {
    const QList<QMessageBox*> boxes = shownBoxes();
    ASSERT_EQ(boxes.size(), 1);
    QMessageBox* box = boxes.front();
    const QRect screen = box->screen()->availableGeometry();
    EXPECT_TRUE(screen.contains(box->frameGeometry()))
        << "the dialog " << box->frameGeometry().width() << "x" << box->frameGeometry().height()
        << " does not fit the screen " << screen.width() << "x" << screen.height();
    EXPECT_LE(box->text().count('\n'), 12) << box->text().toStdString();
    EXPECT_TRUE(box->text().contains(part)) << box->text().toStdString();
    for (const QChar c : box->text())
        EXPECT_TRUE(c == '\n' || c.category() != QChar::Other_Control)
            << "a raw control character U+" << std::hex << int(c.unicode());
}

class WindowFiles : public ::testing::TestWithParam<Hostile> {
  protected:
    void SetUp() override { showMainWindow(window); }
    void TearDown() override {
        closeBoxes();
        window.reset();
    }
    std::unique_ptr<MainWindow> window;
};

TEST_P(WindowFiles, RecentStudiesGiveOneDialogAndTheStudyOpens) {
    const Hostile h = GetParam();
    const fs::path file = configFile("recent-studies.json");
    make(h, file);
    QElapsedTimer clock;
    clock.start();
    QSignalSpy loaded(window.get(), &MainWindow::studyLoaded);
    window->openStudy(StudyRequest{});  // the first study loaded reads the list
    ASSERT_TRUE(
        QTest::qWaitFor([&] { return loaded.count() > 0 && !shownBoxes().isEmpty(); }, 30000))
        << window->lastError().toStdString();
    const double seconds = clock.elapsed() / 1000.0;
    RecordProperty("seconds", std::to_string(seconds));
    EXPECT_LT(seconds, 15) << "the study and the dialog, never blocked by the file";
    QTest::qWait(200);  // no second dialog follows
    expectOneBoxOnScreenSaying(says(h));
    EXPECT_TRUE(shownBoxes().front()->text().contains(QString::fromStdString(file.string())));
    struct stat st {};
    ASSERT_EQ(::lstat(file.c_str(), &st), 0);
    if (h == Hostile::DevZero) {
        EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the link to /dev/zero is left as it is";
    }
    if (h == Hostile::Fifo) {
        EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the pipe is left as it is";
    }
    if (h == Hostile::FiftyMegabytes) {
        // A regular file that is no list is replaced by a new one, and the dialog said so.
        EXPECT_TRUE(shownBoxes().front()->text().contains("A new list was written"));
        ASSERT_EQ(window->recentStudies().size(), 1u);
    }
    if (h == Hostile::DevZero || h == Hostile::Fifo) {
        EXPECT_TRUE(window->recentStudies().empty());
    }
    std::error_code ec;
    fs::remove(file, ec);
}

TEST_P(WindowFiles, ArchiveNodesGiveOneDialog) {
    const Hostile h = GetParam();
    const fs::path file = configFile("archive-nodes.json");
    make(h, file);
    QElapsedTimer clock;
    clock.start();
    window->showArchiveDialog();
    ASSERT_TRUE(QTest::qWaitFor([&] { return !shownBoxes().isEmpty(); }, 10000));
    EXPECT_LT(clock.elapsed(), 5000);
    QTest::qWait(200);
    expectOneBoxOnScreenSaying(says(h));
    struct stat st {};
    ASSERT_EQ(::lstat(file.c_str(), &st), 0);
    if (h == Hostile::Fifo) {
        EXPECT_TRUE(S_ISFIFO(st.st_mode));
    }
    std::error_code ec;
    fs::remove(file, ec);
}

INSTANTIATE_TEST_SUITE_P(Hostile, WindowFiles,
                         ::testing::Values(Hostile::DevZero, Hostile::Fifo, Hostile::FiftyMegabytes,
                                           Hostile::NotJson),
                         [](const ::testing::TestParamInfo<Hostile>& p) {
                             return nameOf(p.param);
                         });

// 100,000 bad nodes (and a few good ones): read at once, summarised in one short dialog; the good
// nodes are kept.
TEST(WindowFilesNodes, AHundredThousandBadNodesGiveOneShortDialogAtOnce) {
    const fs::path file = configFile("archive-nodes.json");
    {
        std::ofstream f(file);
        f << "{\"nodes\": [{\"name\": \"Good\", \"kind\": \"dicom\", \"aet\": \"ORTHANC\", "
             "\"host\": \"127.0.0.1\", \"port\": 4242}";
        for (int i = 0; i < 100000; ++i)
            f << ",{}";
        f << "]}";
    }
    QElapsedTimer clock;
    clock.start();
    const ArchiveNodeList list = loadArchiveNodes(QString::fromStdString(file.string()));
    const double readSeconds = clock.elapsed() / 1000.0;
    RecordProperty("read_seconds", std::to_string(readSeconds));
    EXPECT_LT(readSeconds, 2.0);
    ASSERT_EQ(list.nodes.size(), 1u) << "the good node is kept";
    EXPECT_LE(list.problem.count('\n'), 8) << list.problem.toStdString();
    EXPECT_TRUE(list.problem.startsWith(
        QString("100000 of the 100001 archives in %1 were not read (only the first %2 are read)")
            .arg(QString::fromStdString(file.string()))
            .arg(kMaxArchiveNodes)))
        << list.problem.toStdString();
    EXPECT_TRUE(list.problem.contains("... and ")) << list.problem.toStdString();

    MainWindow window;
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    clock.restart();
    window.showArchiveDialog();
    ASSERT_TRUE(QTest::qWaitFor([&] { return !shownBoxes().isEmpty(); }, 10000));
    EXPECT_LT(clock.elapsed(), 5000) << "the dialog within seconds, the window never frozen";
    QTest::qWait(200);
    expectOneBoxOnScreenSaying("were not read");
    closeBoxes();
    fs::remove(file);
}

// A host with control characters (a terminal's escape codes) is refused, and shown escaped.
TEST(WindowFilesNodes, AHostWithControlCharactersIsRefused) {
    const fs::path file = configFile("archive-nodes.json");
    std::ofstream(file) << "{\"nodes\": [{\"name\": \"Evil\", \"kind\": \"dicom\", \"aet\": "
                           "\"ORTHANC\", \"host\": \"pacs\\u001b]0;owned\\u0007\", \"port\": 4242},"
                           "{\"name\": \"Bell\\u0007\", \"kind\": \"dicom\", \"aet\": \"ORTHANC\", "
                           "\"host\": \"127.0.0.1\", \"port\": 4242}]}";
    const ArchiveNodeList list = loadArchiveNodes(QString::fromStdString(file.string()));
    EXPECT_TRUE(list.nodes.empty());
    EXPECT_TRUE(list.problem.contains("2 of the 2 archives")) << list.problem.toStdString();
    EXPECT_TRUE(list.problem.contains("Host:")) << list.problem.toStdString();
    EXPECT_TRUE(list.problem.contains("pacs\\x1b]0;owned\\x07")) << list.problem.toStdString();
    EXPECT_TRUE(list.problem.contains("Name:")) << list.problem.toStdString();
    for (const QChar c : list.problem)
        EXPECT_TRUE(c == '\n' || c.category() != QChar::Other_Control)
            << "a raw control character U+" << std::hex << int(c.unicode());
    ArchiveNode n;
    n.name = "PACS";
    n.aet = "ORTHANC";
    n.host = "pacs\r\nX-Injected: 1";
    n.port = 104;
    EXPECT_THROW(checkArchiveNode(n), UsageError);
    fs::remove(file);
}

}  // namespace
}  // namespace clearview::app
