// Opening a study in the background: a DICOM folder is scanned first (one image series opens at
// once, several show the series browser, none is an error), then the study is loaded, with a
// progress bar and Cancel in the window's status bar. Whatever is shown stays until the new
// study is complete; a newer request abandons an older one, whose outcome is then dropped.
#pragma once

#include <QObject>
#include <QPointer>
#include <QString>

#include <functional>
#include <memory>

#include "app/common/Study.h"
#include "app/gui/BackgroundTask.h"
#include "app/gui/SeriesBrowser.h"
#include "io/DicomSeries.h"

class QMainWindow;
class QProgressBar;
class QPushButton;

namespace clearview::app {

class StudyLoader : public QObject {
    Q_OBJECT
  public:
    // Puts the progress bar and Cancel into window's status bar; limits() is asked at each load.
    StudyLoader(QMainWindow* window, std::function<seg::VolumeLimits()> limits);

    void open(const StudyRequest& request);
    void browse(const QString& folder);
    void cancel();
    bool isLoading() const { return load_.isRunning() || scan_.isRunning(); }
    SeriesBrowser* seriesBrowser() const { return browser_; }

  signals:
    void loaded(std::shared_ptr<clearview::app::Study> study,
                const clearview::app::StudyRequest& request);
    // A load that failed ("Cannot open the study") or a folder without a series to open.
    void failed(const QString& title, const QString& message);
    void loadCancelled();
    // After every load's outcome (loaded, failed or cancelled), not a folder scan's.
    void loadEnded();
    void seriesListed();  // the series browser is showing

  private:
    void startProgress(const QString& what);
    void stopProgress();
    void scanned(io::FolderScan&& scan);

    QMainWindow* window_;
    std::function<seg::VolumeLimits()> limits_;
    QProgressBar* bar_ = nullptr;
    QPushButton* cancel_ = nullptr;
    QPointer<SeriesBrowser> browser_;
    QString scanFolder_;
    StudyRequest pending_;
    BackgroundTask<std::shared_ptr<Study>> load_;
    BackgroundTask<io::FolderScan> scan_;
};

}  // namespace clearview::app
