// The closest-approach tool: a dialog to choose a segment and what it comes closest to, the
// search on a worker thread, and the answer pinned as the hotspot with both points drawn.
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QStatusBar>

#include "app/common/Presets.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace clearview::app {

bool MainWindow::showClosestApproach(const std::vector<std::string>& segments) {
    if (!study_ || segments.empty()) {
        showError("Closest approach", "Open a study with segments (a label map) first.");
        return false;
    }
    const std::shared_ptr<const Study> study = study_;  // the worker holds it
    const render::ViewSettings settings = viewport_->settings();
    statusBar()->showMessage("Finding where " + QString::fromStdString(segments.front()) +
                             " comes closest...");
    closestTask_.start(
        [study, settings, segments] { return app::closestApproach(*study, settings, segments); });
    return true;
}

void MainWindow::closestApproachFound(const ClosestApproach& c) {
    statusBar()->clearMessage();
    viewport_->showClosestApproach(c);
    auto at = [](const Vec3& p) {
        return QString("L %1 P %2 S %3")
            .arg(p.x, 0, 'f', 1)
            .arg(p.y, 0, 'f', 1)
            .arg(p.z, 0, 'f', 1);
    };
    statusBar()->showMessage(
        QString("Closest approach: %1 to %2 %3 (%4 and %5); the hotspot is pinned there")
            .arg(QString::fromStdString(c.nameA), QString::fromStdString(c.nameB),
                 QString::fromStdString(distanceText(c.distanceMm, c.stepMm)), at(c.lpsA),
                 at(c.lpsB)),
        60000);
}

void MainWindow::closestApproachDialog() {
    if (!study_ || !study_->labels || study_->labels->segments.empty()) {
        showError("Closest approach",
                  "The closest approach is measured from a segment: open a study with a label map "
                  "first.");
        return;
    }
    QDialog dialog(this);
    dialog.setWindowTitle("Closest Approach");
    auto* form = new QFormLayout(&dialog);
    auto* from = new QComboBox(&dialog);
    auto* to = new QComboBox(&dialog);
    const render::ViewSettings& s = viewport_->settings();
    for (const render::Layer& l : s.layers)
        if (l.visible && l.role == render::LayerRole::Context &&
            (l.source == render::LayerSource::Iso || l.source == render::LayerSource::Segment)) {
            to->addItem(
                QString("the context surface (%1)").arg(QString::fromStdString(layerSpec(l))),
                QString());
            break;
        }
    for (const Segment& segment : study_->labels->segments) {
        const QString name = QString::fromStdString(segment.name);
        from->addItem(name, name);
        to->addItem(name, name);
    }
    for (const render::Layer& l : s.layers)  // the first focus segment to start with
        if (l.role == render::LayerRole::Focus && l.source == render::LayerSource::Segment) {
            const QString name = QString::fromStdString(l.name);
            if (from->findData(name) < 0)
                from->insertItem(0, name, name);
            from->setCurrentIndex(from->findData(name));
            break;
        }
    form->addRow("Segment", from);
    form->addRow("comes closest to", to);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    form->addRow(buttons);
    if (dialog.exec() != QDialog::Accepted)
        return;
    std::vector<std::string> names{from->currentData().toString().toStdString()};
    if (const QString other = to->currentData().toString(); !other.isEmpty())
        names.push_back(other.toStdString());
    showClosestApproach(names);
}

}  // namespace clearview::app
