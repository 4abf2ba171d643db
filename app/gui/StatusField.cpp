#include "app/gui/StatusField.h"

#include <QPainter>
#include <QResizeEvent>

namespace clearview::app {

StatusField::StatusField(const QString& objectName, int minimumWidth, QWidget* parent)
    : QLabel(parent), minimumWidth_(minimumWidth) {
    setObjectName(objectName);
    setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    setTextFormat(Qt::PlainText);
}

void StatusField::setFullText(const QString& text) {
    setText(text);
    updateGeometry();  // a field as wide as its text asks for its new width
    updateToolTip();
}

bool StatusField::isElided() const {
    return fontMetrics().horizontalAdvance(text()) > contentsRect().width();
}

QSize StatusField::minimumSizeHint() const {
    return {minimumWidth_, QLabel::minimumSizeHint().height()};
}

QSize StatusField::sizeHint() const {
    return {std::max(minimumWidth_, fontMetrics().horizontalAdvance(text()) + 8),
            QLabel::sizeHint().height()};
}

void StatusField::paintEvent(QPaintEvent*) {
    QPainter p(this);
    const QRect r = contentsRect();
    p.setPen(palette().color(foregroundRole()));
    p.drawText(r, Qt::AlignLeft | Qt::AlignVCenter,
               fontMetrics().elidedText(text(), Qt::ElideRight, r.width()));
}

void StatusField::resizeEvent(QResizeEvent* event) {
    QLabel::resizeEvent(event);
    updateToolTip();
}

void StatusField::updateToolTip() {
    setToolTip(isElided() ? text() : QString());
}

}  // namespace clearview::app
