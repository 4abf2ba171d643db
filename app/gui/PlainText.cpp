#include "app/gui/PlainText.h"

#include <QLabel>
#include <QMessageBox>

namespace clearview::app {

void plainLabels(QWidget* w) {
    for (QLabel* l : w->findChildren<QLabel*>())
        l->setTextFormat(Qt::PlainText);
}

QMessageBox* showPlainError(QWidget* parent, const QString& title, const QString& message) {
    auto* box = new QMessageBox(QMessageBox::Critical, title, message, QMessageBox::Ok, parent);
    box->setTextFormat(Qt::PlainText);
    plainLabels(box);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
    return box;
}

}  // namespace clearview::app
