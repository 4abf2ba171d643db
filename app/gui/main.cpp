// clearview: the ClearView desktop application (`clearview --help` lists the options; the manual
// page is resources/desktop/clearview.1).
//   clearview [FOLDER|FILE] [--labels FILE] [--label-names FILE] [--sample head|abdomen]
//             [--series UID|N] [--session FILE.json]
// With no argument it opens the bundled sample head CT; a folder of several series opens the
// series browser (unless --series or --labels picks one). For tests and scripts:
//   --screenshot FILE.png  saves the first frame that shows the study, then quits.
//   --report-first-frame   says on stderr when the study's first frame (the low-resolution
//                          preview) and its full frame reached the screen, in ms since launch.
// The command line is read before the window system is opened, so --help and a usage error need
// no display.
#include <QApplication>
#include <QCommandLineParser>
#include <QFileInfo>
#include <QSurfaceFormat>
#include <QTimer>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>  // clock_gettime, CLOCK_BOOTTIME (POSIX)
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/common/ExitCodes.h"
#include "app/common/MemoryPolicy.h"
#include "app/common/RenderSetup.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace {

// Milliseconds from the process's start (/proc/self/stat, in clock ticks since boot) to now: what
// the dynamic loader and static constructors took before main(). 0 where it cannot be read.
double msBeforeMain() {
    std::ifstream f("/proc/self/stat");
    std::string line;
    std::getline(f, line);
    const std::size_t close = line.rfind(')');
    if (close == std::string::npos)
        return 0;
    std::istringstream fields(line.substr(close + 2));  // from field 3, the state
    std::string field;
    for (int i = 3; i < 22 && fields >> field;)
        ++i;
    unsigned long long startTicks = 0;
    if (!(fields >> startTicks))
        return 0;
    timespec now{};
    clock_gettime(CLOCK_BOOTTIME, &now);
    const double startMs = 1000.0 * double(startTicks) / double(sysconf(_SC_CLK_TCK));
    return std::max(0.0, now.tv_sec * 1000.0 + now.tv_nsec / 1e6 - startMs);
}

}  // namespace

int main(int argc, char** argv) {
    clearview::app::reuseFreedMemory();  // app/common/MemoryPolicy.h: fewer page faults
    const auto mainEntered = std::chrono::steady_clock::now();
    const double beforeMainMs = msBeforeMain();
    QSurfaceFormat format;
    format.setVersion(4, 5);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(0);
    format.setSamples(0);
    QSurfaceFormat::setDefaultFormat(format);

    // The arguments as given: QApplication takes out those it knows, "--session" among them (X11
    // session management), which is ClearView's own option here.
    QStringList args;
    for (int i = 0; i < argc; ++i)
        args << QString::fromLocal8Bit(argv[i]);
    QCommandLineParser parser;
    parser.setApplicationDescription(
        "ClearView: focus+context views of CT studies (Krüger, Schneider and Westermann, IEEE "
        "Visualization 2006).\nFor research and teaching; not a medical device; not for "
        "diagnosis.\nWithout FOLDER|FILE the bundled head sample opens.");
    const QCommandLineOption help = parser.addHelpOption();
    const QCommandLineOption version = parser.addVersionOption();
    const QCommandLineOption labels("labels", "a label map over the study's grid", "FILE");
    const QCommandLineOption labelNames("label-names", "the label map's names (TSV)", "FILE");
    const QCommandLineOption sample("sample", "a bundled sample: head or abdomen", "NAME");
    const QCommandLineOption series("series", "the series of the folder to open: its UID or number",
                                    "UID|N");
    const QCommandLineOption session("session", "a session saved by the window or the CLI", "FILE");
    const QCommandLineOption screenshot(
        "screenshot", "saves the first frame that shows the study as a PNG, then quits", "FILE");
    const QCommandLineOption reportFirstFrame(
        "report-first-frame",
        "says on stderr when the first frame and the full frame reached the screen");
    parser.addOptions({labels, labelNames, sample, series, session, screenshot, reportFirstFrame});
    parser.addPositionalArgument("FOLDER|FILE",
                                 "a DICOM folder (several series open the series browser) or a "
                                 "volume file (NIfTI, NRRD, MetaImage, VTK image)",
                                 "[FOLDER|FILE]");
    if (!parser.parse(args)) {
        std::cerr << "clearview: " << parser.errorText().toStdString()
                  << " (clearview --help lists the options)\n";
        return clearview::app::kExitUsage;
    }
    if (parser.isSet(help) || parser.optionNames().contains("help-all")) {
        // Read before the application object exists, whose name the usage line would take.
        std::cout << parser.helpText().replace("<executable_name>", "clearview").toStdString();
        return clearview::app::kExitSuccess;
    }
    if (parser.isSet(version)) {
        std::cout << "clearview " CLEARVIEW_VERSION "\n";
        return clearview::app::kExitSuccess;
    }

    clearview::app::StudyRequest request;
    request.labelsFile = parser.value(labels).toStdString();
    request.labelNames = parser.value(labelNames).toStdString();
    request.sample = parser.value(sample).toStdString();
    request.series = parser.value(series).toStdString();
    for (const QString& a : parser.positionalArguments()) {
        if (QFileInfo(a).isDir())
            request.dicomFolder = a.toStdString();
        else
            request.volumeFile = a.toStdString();
    }
    const QString screenshotFile = parser.value(screenshot), sessionFile = parser.value(session);
    const bool reportFrames = parser.isSet(reportFirstFrame);

    clearview::app::setUpRender();
    QApplication app(argc, argv);
    QApplication::setApplicationName("ClearView");
    QApplication::setApplicationVersion(CLEARVIEW_VERSION);

    clearview::app::MainWindow window;
    window.show();
    if (!sessionFile.isEmpty())
        window.openSession(sessionFile);
    else if (!request.dicomFolder.empty() && request.series.empty() && request.labelsFile.empty() &&
             screenshotFile.isEmpty())
        window.browseFolder(
            QString::fromStdString(request.dicomFolder));  // several series: the browser
    else
        window.openStudy(request);

    // When the frames reached the screen: after the widget's frame was composed and swapped.
    bool firstShown = false, fullShown = false;
    if (reportFrames)
        QObject::connect(window.viewport(), &clearview::app::Viewport::frameSwapped, &window, [&] {
            const clearview::app::Viewport* v = window.viewport();
            const double ms = beforeMainMs + std::chrono::duration<double, std::milli>(
                                                 std::chrono::steady_clock::now() - mainEntered)
                                                 .count();
            const QSize px = v->lastRenderSize();
            const std::string size = std::to_string(px.width()) + "x" + std::to_string(px.height());
            if (!firstShown && (v->showsPreview() || v->hasRenderedVolume())) {
                firstShown = true;
                std::cerr << "clearview: first frame on screen after " << ms << " ms ("
                          << (v->showsPreview() ? "preview " : "") << size << ")\n";
            }
            if (!fullShown && v->hasRenderedVolume()) {
                fullShown = true;
                std::cerr << "clearview: full frame on screen after " << ms << " ms (" << size
                          << ")\n";
            }
        });

    // Both live until main returns, longer than every connection below.
    int status = 1;  // the screenshot not (yet) saved
    bool shotTaken = false;
    if (!screenshotFile.isEmpty()) {
        QObject::connect(&window, &clearview::app::MainWindow::loadFailed, [&](const QString& m) {
            std::cerr << "clearview: " << m.toStdString() << "\n";
            status = clearview::app::kExitInput;
            app.exit(status);
        });
        QObject::connect(window.viewport(), &clearview::app::Viewport::frameRendered, &window, [&] {
            if (shotTaken || !window.viewport()->hasRenderedVolume() ||
                window.viewport()->isPreparingSegments())
                return;
            shotTaken = true;
            QTimer::singleShot(0, &window, [&] {
                if (window.viewport()->grabFramebuffer().save(screenshotFile))
                    status = clearview::app::kExitSuccess;
                app.exit(status);
            });
        });
        QObject::connect(
            window.viewport(), &clearview::app::Viewport::graphicsFailed, [&](const QString& m) {
                std::cerr << "clearview: graphics failure: " << m.toStdString() << "\n";
                app.exit(clearview::app::kExitGraphics);
            });
    }
    return app.exec();
}
