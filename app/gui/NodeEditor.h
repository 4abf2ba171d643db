// The dialog that adds or edits one archive of File > Archive... (ArchiveDialog.h).
#pragma once

#include <QDialog>

#include <string>
#include <vector>

#include "app/gui/ArchiveNodes.h"

class QComboBox;
class QLabel;
class QLineEdit;
class QSpinBox;

namespace clearview::app {

// Add or edit one archive: its name, DICOM (AE title, host, port, our AE title, C-GET or C-MOVE
// to a port of ours) or DICOMweb (URL), and the timeout. OK is refused, with the reason shown,
// until the node is one the CLI would take and its name is not taken.
class NodeEditor : public QDialog {
    Q_OBJECT
  public:
    NodeEditor(const ArchiveNode& node, std::vector<std::string> takenNames, QWidget* parent);
    ArchiveNode node() const;

    QLineEdit *name = nullptr, *aet = nullptr, *host = nullptr, *ourAet = nullptr, *url = nullptr;
    QComboBox *kind = nullptr, *retrieveWith = nullptr;
    QSpinBox *port = nullptr, *movePort = nullptr, *timeout = nullptr;
    QLabel* problem = nullptr;

    void accept() override;

  private:
    void showKind();
    std::vector<std::string> taken_;
};

}  // namespace clearview::app
