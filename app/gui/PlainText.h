// Text from files and archives shown as it is: never as markup (an <img> in a patient name or an
// archive's answer must not make Qt load a file; docs/CLI.md, Archives).
#pragma once

#include <QString>

class QMessageBox;
class QWidget;

namespace clearview::app {

// Every label under `w` shows its text as plain text.
void plainLabels(QWidget* w);

// A window-modal error box over `parent` whose text is plain text, deleted when closed; it does
// not block the event loop.
QMessageBox* showPlainError(QWidget* parent, const QString& title, const QString& message);

}  // namespace clearview::app
