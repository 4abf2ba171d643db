// clearview: the ClearView desktop application.
//   clearview [FOLDER|FILE] [--labels FILE] [--label-names FILE] [--sample head|abdomen]
//             [--series UID|N] [--session FILE.json]
// With no argument it opens the bundled sample head CT; a folder of several series opens the
// series browser (unless --series or --labels picks one). For tests and scripts:
//   --screenshot FILE.png  saves the first frame that shows the study, then quits.
#include <QApplication>
#include <QFileInfo>
#include <QSurfaceFormat>
#include <QTimer>

#include <iostream>

#include "app/common/ExitCodes.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

int main(int argc, char** argv) {
    QSurfaceFormat format;
    format.setVersion(4, 5);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(0);
    format.setSamples(0);
    QSurfaceFormat::setDefaultFormat(format);

    QApplication app(argc, argv);
    QApplication::setApplicationName("ClearView");

    cv::app::StudyRequest request;
    QString screenshot, session;
    const QStringList args = QApplication::arguments();
    for (int i = 1; i < args.size(); ++i) {
        const QString& a = args[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= args.size()) {
                std::cerr << "clearview: " << a.toStdString() << " needs a value\n";
                std::exit(cv::app::kExitUsage);
            }
            return args[++i].toStdString();
        };
        if (a == "--labels")
            request.labelsFile = value();
        else if (a == "--label-names")
            request.labelNames = value();
        else if (a == "--sample")
            request.sample = value();
        else if (a == "--series")
            request.series = value();
        else if (a == "--screenshot")
            screenshot = QString::fromStdString(value());
        else if (a == "--session")
            session = QString::fromStdString(value());
        else if (a.startsWith("--")) {
            std::cerr << "clearview: unknown option " << a.toStdString() << "\n";
            return cv::app::kExitUsage;
        } else if (QFileInfo(a).isDir())
            request.dicomFolder = a.toStdString();
        else
            request.volumeFile = a.toStdString();
    }

    cv::app::MainWindow window;
    window.show();
    if (!session.isEmpty())
        window.openSession(session);
    else if (!request.dicomFolder.empty() && request.series.empty() && request.labelsFile.empty() &&
             screenshot.isEmpty())
        window.browseFolder(
            QString::fromStdString(request.dicomFolder));  // several series: the browser
    else
        window.openStudy(request);

    // Both live until main returns, longer than every connection below.
    int status = 1;  // the screenshot not (yet) saved
    bool shotTaken = false;
    if (!screenshot.isEmpty()) {
        QObject::connect(&window, &cv::app::MainWindow::loadFailed, [&](const QString& m) {
            std::cerr << "clearview: " << m.toStdString() << "\n";
            status = cv::app::kExitInput;
            app.exit(status);
        });
        QObject::connect(window.viewport(), &cv::app::Viewport::frameRendered, &window, [&] {
            if (shotTaken || !window.viewport()->hasRenderedVolume() ||
                window.viewport()->isPreparingSegments())
                return;
            shotTaken = true;
            QTimer::singleShot(0, &window, [&] {
                if (window.viewport()->grabFramebuffer().save(screenshot))
                    status = cv::app::kExitSuccess;
                app.exit(status);
            });
        });
        QObject::connect(
            window.viewport(), &cv::app::Viewport::graphicsFailed, [&](const QString& m) {
                std::cerr << "clearview: graphics failure: " << m.toStdString() << "\n";
                app.exit(cv::app::kExitGraphics);
            });
    }
    return app.exec();
}
