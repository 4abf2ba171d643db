// The study information dialog: what `clearview-render --info` reports (grid, spacing, origin,
// orientation, modality, UIDs, slices, value range, notices, segments with voxels and centroids),
// with the patient and study as a radiologist identifies them. Shown only in the window, never
// logged.
#pragma once

#include <QDialog>
#include <QString>

#include "app/common/Study.h"

namespace clearview::app {

// The same facts as HTML (also what the dialog shows; tests read it).
QString studyInformationHtml(const Study& study);

class StudyInfoDialog : public QDialog {
    Q_OBJECT
  public:
    StudyInfoDialog(const Study& study, QWidget* parent = nullptr);
};

}  // namespace clearview::app
