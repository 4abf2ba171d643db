#include "app/gui/StudyLoader.h"

#include <QMainWindow>
#include <QProgressBar>
#include <QPushButton>
#include <QStatusBar>

#include "app/gui/SeriesBrowser.h"

namespace clearview::app {

StudyLoader::StudyLoader(QMainWindow* window, std::function<seg::VolumeLimits()> limits)
    : QObject(window),
      window_(window),
      limits_(std::move(limits)),
      load_(this, {.done =
                       [this](std::shared_ptr<Study>&& study) {
                           stopProgress();
                           emit loaded(std::move(study), pending_);
                           emit loadEnded();
                       },
                   .failed =
                       [this](const QString& error) {
                           stopProgress();
                           emit failed("Cannot open the study", error);
                           emit loadEnded();
                       },
                   .cancelled =
                       [this] {
                           stopProgress();
                           window_->statusBar()->showMessage("Loading cancelled", 4000);
                           emit loadCancelled();
                           emit loadEnded();
                       }}),
      scan_(this, {.done =
                       [this](io::FolderScan&& scan) {
                           stopProgress();
                           scanned(std::move(scan));
                       },
                   .failed =
                       [this](const QString& error) {
                           stopProgress();
                           emit failed("Cannot open the folder", error);
                       },
                   .cancelled =
                       [this] {
                           stopProgress();
                           window_->statusBar()->showMessage("Scanning cancelled", 4000);
                       }}) {
    bar_ = new QProgressBar(window);
    bar_->setRange(0, 100);
    bar_->setMaximumWidth(220);
    bar_->hide();
    cancel_ = new QPushButton("Cancel", window);
    cancel_->hide();
    connect(cancel_, &QPushButton::clicked, this, &StudyLoader::cancel);
    window->statusBar()->addPermanentWidget(bar_);
    window->statusBar()->addPermanentWidget(cancel_);
}

void StudyLoader::cancel() {
    load_.cancel();
    scan_.cancel();
}

void StudyLoader::startProgress(const QString& what) {
    // One request at a time: a newer one abandons the older (its outcome is dropped).
    load_.abandon();
    scan_.abandon();
    bar_->setValue(0);
    bar_->show();
    cancel_->show();
    window_->statusBar()->showMessage(what);
}

void StudyLoader::stopProgress() {
    bar_->hide();
    cancel_->hide();
    window_->statusBar()->clearMessage();
}

namespace {

// For the worker: the bar is updated on the UI thread; Cancel (or a newer request) stops it.
io::Progress progressOn(const QPointer<QProgressBar>& bar, const TaskControl& control) {
    return [control, bar](double f) {
        QMetaObject::invokeMethod(
            bar,
            [bar, f] {
                if (bar)
                    bar->setValue(int(f * 100));
            },
            Qt::QueuedConnection);
        return !control.stopRequested();
    };
}

}  // namespace

void StudyLoader::open(const StudyRequest& request) {
    startProgress("Loading...");
    pending_ = request;
    load_.start([request, limits = limits_(), bar = QPointer(bar_)](const TaskControl& control) {
        return std::make_shared<Study>(
            loadStudy(request, progressOn(bar, control), VolumeTarget{limits, {}}));
    });
}

void StudyLoader::browse(const QString& folder) {
    startProgress("Scanning " + folder + "...");
    scanFolder_ = folder;
    scan_.start([folder, bar = QPointer(bar_)](const TaskControl& control) {
        return io::scanDicomFolder(folder.toStdString(), progressOn(bar, control));
    });
}

void StudyLoader::scanned(io::FolderScan&& scan) {
    int images = 0;
    for (const io::SeriesEntry& e : scan.series)
        images += e.images ? 1 : 0;
    if (images == 0) {
        const std::string notice = scan.notice(scanFolder_.toStdString());
        emit failed("Cannot open the folder",
                    scanFolder_ + ": no DICOM image series found in this folder" +
                        (notice.empty() ? QString() : "\n" + QString::fromStdString(notice)));
        return;
    }
    if (images == 1) {
        open(StudyRequest{scanFolder_.toStdString(), "", "", "", "", ""});
        return;
    }
    if (browser_)
        browser_->deleteLater();
    browser_ = new SeriesBrowser(scanFolder_, scan, window_);
    connect(browser_, &SeriesBrowser::seriesChosen, this,
            [this](const QString& folder, const QString& selector) {
                open(StudyRequest{folder.toStdString(), selector.toStdString(), "", "", "", ""});
            });
    connect(browser_, &SeriesBrowser::segmentationChosen, this,
            [this](const QString& folder, const QString& seg) {
                open(StudyRequest{folder.toStdString(), "", "", seg.toStdString(), "", ""});
            });
    browser_->open();
    emit seriesListed();
}

}  // namespace clearview::app
