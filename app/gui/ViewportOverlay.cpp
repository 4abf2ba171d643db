#include "app/gui/ViewportOverlay.h"

#include <QPainter>

#include "app/common/Annotations.h"

namespace clearview::app {

namespace {

// Text with a black shadow one pixel down and right, readable over any surface.
template <typename P>
void shadowed(QPainter& painter, P at, const QString& text, const QColor& colour) {
    painter.setPen(Qt::black);
    painter.drawText(at + P(1, 1), text);
    painter.setPen(colour);
    painter.drawText(at, text);
}

}  // namespace

void paintOverlay(QPainter& painter, const OverlayContent& c) {
    painter.setRenderHint(QPainter::Antialiasing);
    const double dpr = c.devicePixelRatio;
    auto toWidget = [&](const Vec3& lps) -> std::optional<QPointF> {
        const auto px = c.camera.project(lps, c.width, c.height);
        if (!px)
            return std::nullopt;
        return QPointF((*px)[0] / dpr, (*px)[1] / dpr);
    };
    // The patient's directions at the edges of the view.
    QFont bold = painter.font();
    bold.setBold(true);
    painter.setFont(bold);
    painter.setPen(QColor(255, 220, 0));
    const QRect r = c.rect.adjusted(6, 4, -6, -4);
    if (c.orientationKnown) {
        const auto letters = edgeLetters(c.camera);
        painter.drawText(r, Qt::AlignLeft | Qt::AlignVCenter, QString::fromStdString(letters[0]));
        painter.drawText(r, Qt::AlignRight | Qt::AlignVCenter, QString::fromStdString(letters[1]));
        painter.drawText(r, Qt::AlignHCenter | Qt::AlignTop, QString::fromStdString(letters[2]));
        painter.drawText(r, Qt::AlignHCenter | Qt::AlignBottom, QString::fromStdString(letters[3]));
    } else {
        painter.drawText(r, Qt::AlignHCenter | Qt::AlignTop, "orientation unknown");
    }
    // Bottom left: whether the hotspot follows the cursor or stays where it was pinned.
    if (c.hotspotShown) {
        const QString state =
            c.pinned ? "Hotspot pinned (click or Space to follow)" : "Hotspot follows the cursor";
        painter.setPen(Qt::black);
        painter.drawText(r.translated(1, 1), Qt::AlignLeft | Qt::AlignBottom, state);
        painter.setPen(c.pinned ? QColor(255, 160, 60) : QColor(160, 220, 255));
        painter.drawText(r, Qt::AlignLeft | Qt::AlignBottom, state);
    }
    // Beside the cursor: how close the focus is (the same figures as the status bar).
    if (!c.cursorNote.isEmpty() && c.rect.contains(c.cursorAt))
        shadowed(painter, c.cursorAt + QPoint(16, 20), c.cursorNote, QColor(255, 255, 255));
    // The closest approach, while the hotspot stays where it put it.
    if (c.closest) {
        const auto a = toWidget(c.closest->lpsA), b = toWidget(c.closest->lpsB);
        if (a && b) {
            const QColor cyan(0, 230, 255);
            painter.setPen(QPen(cyan, 2));
            painter.drawLine(*a, *b);
            painter.drawEllipse(*a, 4, 4);
            painter.drawEllipse(*b, 4, 4);
            const QString text = QString("%1 to %2: %3")
                                     .arg(QString::fromStdString(c.closest->nameA),
                                          QString::fromStdString(c.closest->nameB),
                                          QString::fromStdString(distanceText(c.closest->distanceMm,
                                                                              c.closest->stepMm)));
            shadowed(painter, (*a + *b) / 2 + QPointF(10, -10), text, cyan);
        }
    }
    if (c.ruler.empty())
        return;
    std::vector<QPointF> ends;
    for (const Vec3& p : c.ruler)
        if (const auto at = toWidget(p))
            ends.push_back(*at);
    const QColor yellow(255, 220, 0);
    painter.setPen(QPen(yellow, 2));
    for (const QPointF& e : ends)
        painter.drawEllipse(e, 4, 4);
    if (ends.size() == 2) {
        painter.drawLine(ends[0], ends[1]);
        const QString text =
            QString::fromStdString(distanceText(length(c.ruler[1] - c.ruler[0]), c.distanceStepMm));
        shadowed(painter, (ends[0] + ends[1]) / 2 + QPointF(8, -8), text, yellow);
    }
}

}  // namespace clearview::app
