#include "app/gui/NodeEditor.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>

#include <algorithm>

#include "app/gui/PlainText.h"
#include "core/Error.h"

namespace clearview::app {

namespace {

QString q(const std::string& s) {
    return QString::fromStdString(s);
}

}  // namespace

NodeEditor::NodeEditor(const ArchiveNode& n, std::vector<std::string> takenNames, QWidget* parent)
    : QDialog(parent), taken_(std::move(takenNames)) {
    setWindowTitle(n.name.empty() ? "Add archive" : "Edit archive " + q(n.name));
    auto* form = new QFormLayout(this);
    name = new QLineEdit(q(n.name), this);
    name->setObjectName("nodeName");
    name->setPlaceholderText("e.g. Radiology PACS");
    kind = new QComboBox(this);
    kind->setObjectName("nodeKind");
    kind->addItems(
        {"DICOM (C-FIND, C-GET/C-MOVE, C-STORE)", "DICOMweb (QIDO-RS, WADO-RS, STOW-RS)"});
    kind->setCurrentIndex(n.kind == ArchiveNode::Kind::Dicom ? 0 : 1);
    aet = new QLineEdit(q(n.aet), this);
    aet->setObjectName("nodeAet");
    aet->setMaxLength(16);
    aet->setPlaceholderText("the archive's AE title, e.g. ORTHANC");
    host = new QLineEdit(q(n.host), this);
    host->setObjectName("nodeHost");
    host->setPlaceholderText("e.g. pacs.hospital.org or 10.0.0.5");
    port = new QSpinBox(this);
    port->setObjectName("nodePort");
    port->setRange(1, 65535);
    port->setValue(std::clamp(n.port, 1, 65535));
    ourAet = new QLineEdit(q(n.ourAet), this);
    ourAet->setObjectName("nodeOurAet");
    ourAet->setMaxLength(16);
    retrieveWith = new QComboBox(this);
    retrieveWith->setObjectName("nodeRetrieveWith");
    retrieveWith->addItems({"C-GET", "C-MOVE to our port"});
    retrieveWith->setCurrentIndex(n.movePort > 0 ? 1 : 0);
    movePort = new QSpinBox(this);
    movePort->setObjectName("nodeMovePort");
    movePort->setRange(1, 65535);
    movePort->setValue(n.movePort > 0 ? n.movePort : 11112);
    url = new QLineEdit(q(n.url), this);
    url->setObjectName("nodeUrl");
    url->setPlaceholderText("http://pacs.hospital.org:8042/dicom-web");
    timeout = new QSpinBox(this);
    timeout->setObjectName("nodeTimeout");
    timeout->setRange(1, 3600);
    timeout->setSuffix(" s");
    timeout->setValue(std::clamp(n.timeoutSeconds, 1, 3600));
    problem = new QLabel(this);
    problem->setObjectName("nodeProblem");
    problem->setStyleSheet("color: #b00000");
    problem->setWordWrap(true);
    form->addRow("&Name", name);
    form->addRow("&Kind", kind);
    form->addRow("Archive &AE title", aet);
    form->addRow("&Host", host);
    form->addRow("&Port", port);
    form->addRow("&Our AE title", ourAet);
    form->addRow("&Retrieve with", retrieveWith);
    form->addRow("C-&MOVE port", movePort);
    form->addRow("&URL", url);
    form->addRow("&Timeout", timeout);
    form->addRow(problem);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, this, &NodeEditor::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(kind, &QComboBox::currentIndexChanged, this, &NodeEditor::showKind);
    connect(retrieveWith, &QComboBox::currentIndexChanged, this, &NodeEditor::showKind);
    showKind();
    plainLabels(this);
    setMinimumWidth(460);
}

void NodeEditor::showKind() {
    auto* form = static_cast<QFormLayout*>(layout());
    const bool dicom = kind->currentIndex() == 0;
    for (QWidget* w :
         {static_cast<QWidget*>(aet), static_cast<QWidget*>(host), static_cast<QWidget*>(port),
          static_cast<QWidget*>(ourAet), static_cast<QWidget*>(retrieveWith)})
        form->setRowVisible(w, dicom);
    form->setRowVisible(movePort, dicom && retrieveWith->currentIndex() == 1);
    form->setRowVisible(url, !dicom);
}

ArchiveNode NodeEditor::node() const {
    ArchiveNode n;
    n.name = name->text().trimmed().toStdString();
    n.kind = kind->currentIndex() == 0 ? ArchiveNode::Kind::Dicom : ArchiveNode::Kind::DicomWeb;
    if (n.kind == ArchiveNode::Kind::Dicom) {
        n.aet = aet->text().toStdString();
        n.host = host->text().trimmed().toStdString();
        n.port = port->value();
        n.ourAet = ourAet->text().toStdString();
        n.movePort = retrieveWith->currentIndex() == 1 ? movePort->value() : 0;
    } else {
        n.url = url->text().trimmed().toStdString();
    }
    n.timeoutSeconds = timeout->value();
    return n;
}

void NodeEditor::accept() {
    const ArchiveNode n = node();
    try {
        checkArchiveNode(n);
        if (std::find(taken_.begin(), taken_.end(), n.name) != taken_.end())
            throw UsageError("Name: another archive is called \"" + n.name + "\"");
    } catch (const std::exception& e) {
        problem->setText(q(e.what()));
        return;
    }
    QDialog::accept();
}

}  // namespace clearview::app
