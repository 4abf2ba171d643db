// The series browser: every image series a DICOM folder holds, grouped by patient and study, in a
// sortable table (patient, ID, study date and description, series number and description,
// modality, body part, kernel, slices, slice thickness). Double-click or Open picks one; picking a
// DICOM Segmentation opens the series it references with its segments.
#pragma once

#include <QDialog>

#include "io/DicomScan.h"

class QLabel;
class QTableWidget;

namespace cv::app {

class SeriesBrowser : public QDialog {
    Q_OBJECT
  public:
    SeriesBrowser(const QString& folder, const io::FolderScan& scan, QWidget* parent = nullptr);

    QTableWidget* table() const { return table_; }
    // The Series Instance UID of the selected row ("" for a series without one: then its number).
    QString selectedSeries() const;

  signals:
    void seriesChosen(const QString& folder, const QString& selector);
    void segmentationChosen(const QString& folder, const QString& segFile);

  private:
    QString folder_;
    QTableWidget* table_ = nullptr;
};

}  // namespace cv::app
