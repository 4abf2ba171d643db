// The series browser: every image series a DICOM folder holds, grouped by patient and study, in a
// sortable table (patient, ID, study date and description, series number and description,
// modality, body part, kernel, slices, slice thickness). Double-click or Open picks one; picking a
// DICOM Segmentation opens the series it references with its segments. A second tab lists the
// local study store's studies and series (retrieved from an archive, imported from folders); one
// picked there opens from the store. Without a folder it shows the store alone.
#pragma once

#include <QDialog>

#include <string>

#include "io/DicomScan.h"

class QLabel;
class QTabWidget;
class QTableWidget;

namespace clearview::app {

// How the window shows DICOM values: a DA as 2015-02-06 (others as they are), a PN with spaces
// for its ^ separators.
QString dicomDateText(const std::string& da);
QString personNameText(const std::string& pn);

class SeriesBrowser : public QDialog {
    Q_OBJECT
  public:
    // `store`: the study store's folder (empty: io::net::StudyStore::defaultRoot()).
    SeriesBrowser(const QString& folder, const io::FolderScan& scan, QWidget* parent = nullptr,
                  const std::string& store = "");
    // The study store alone.
    explicit SeriesBrowser(QWidget* parent, const std::string& store = "");

    QTableWidget* table() const { return table_; }            // the folder's series
    QTableWidget* storeTable() const { return storeTable_; }  // the store's series
    QTabWidget* tabs() const { return tabs_; }
    // The Series Instance UID of the selected row ("" for a series without one: then its number).
    QString selectedSeries() const;

  signals:
    void seriesChosen(const QString& folder, const QString& selector);
    void segmentationChosen(const QString& folder, const QString& segFile);

  private:
    void listStore(const std::string& store);
    void finish();
    void openChosen();

    QString folder_;
    QTableWidget* table_ = nullptr;
    QTableWidget* storeTable_ = nullptr;
    QTabWidget* tabs_ = nullptr;
    QLabel* storeNote_ = nullptr;
};

}  // namespace clearview::app
