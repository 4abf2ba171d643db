#include "app/gui/SliceDock.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include "app/common/SlicePlane.h"
#include "app/gui/SliceView.h"

namespace cv::app {

SliceDock::SliceDock(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    auto* row = new QHBoxLayout;
    auto* wl = new QComboBox(this);
    wl->setObjectName("windowLevel");
    for (const WindowLevel& p : windowLevelPresets())
        wl->addItem(QString("%1  %2/%3").arg(p.name).arg(p.window).arg(p.level));
    row->addWidget(new QLabel("Window/level (HU):", this));
    row->addWidget(wl);
    row->addWidget(new QLabel(
        "click: set the focus point · wheel: next slice · right-drag: window/level", this));
    row->addStretch();
    layout->addLayout(row);
    auto* views = new QHBoxLayout;
    for (SliceOrientation o :
         {SliceOrientation::Axial, SliceOrientation::Coronal, SliceOrientation::Sagittal}) {
        auto* v = new SliceView(o, this);
        views_.push_back(v);
        views->addWidget(v);
        connect(v, &SliceView::focusPicked, this, &SliceDock::focusPicked);
        connect(v, &SliceView::windowLevelChanged, this, [this, v](double w, double l) {
            for (SliceView* other : views_)
                if (other != v)
                    other->setWindowLevel(w, l);
            showInBox(w, l);
        });
    }
    layout->addLayout(views, 1);
    connect(wl, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i < 0 || std::size_t(i) >= windowLevelPresets().size())
            return;  // the "Custom" entry: what a right-drag set, already shown
        const WindowLevel& p = windowLevelPresets()[std::size_t(i)];
        setWindowLevel(p.window, p.level);
    });
}

void SliceDock::setStudy(const std::shared_ptr<const Study>& study) {
    shownAt_.reset();
    for (SliceView* v : views_)
        v->setStudy(study);
}

void SliceDock::setFocusPoint(const Vec3& lps) {
    if (shownAt_ && *shownAt_ == lps)
        return;
    shownAt_ = lps;
    for (SliceView* v : views_)
        v->setFocusPoint(lps);
}

void SliceDock::setWindowLevel(double window, double level) {
    for (SliceView* v : views_)
        v->setWindowLevel(window, level);
    showInBox(window, level);
}

void SliceDock::showInBox(double window, double level) {
    auto* box = findChild<QComboBox*>("windowLevel");
    const QSignalBlocker quiet(box);  // showing the values, not choosing them
    const auto& presets = windowLevelPresets();
    for (std::size_t i = 0; i < presets.size(); ++i)
        if (presets[i].window == window && presets[i].level == level) {
            box->setCurrentIndex(int(i));
            return;
        }
    const QString text = QString("Custom  %1/%2").arg(window, 0, 'f', 0).arg(level, 0, 'f', 0);
    if (box->count() == int(presets.size()))
        box->addItem(text);
    else
        box->setItemText(box->count() - 1, text);
    box->setCurrentIndex(box->count() - 1);
}

void SliceDock::choosePreset(int i) {
    if (auto* box = findChild<QComboBox*>("windowLevel"))
        box->setCurrentIndex(i);
}

double SliceDock::window() const {
    return views_.front()->window();
}
double SliceDock::level() const {
    return views_.front()->level();
}

}  // namespace cv::app
