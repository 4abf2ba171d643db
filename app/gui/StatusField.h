// A field of the status bar: one line of text that never grows past its share of the bar (by
// default it takes the share its stretch gives; with a Preferred size policy, its text's width
// where there is room). Text
// too long for it is drawn cut with an ellipsis, and the whole of it is the tooltip; text()
// stays the whole text. The window's status bar holds its readouts (cursor, hotspot proximity)
// as such fields beside the temporary messages, so that none covers or pushes another.
#pragma once

#include <QLabel>

namespace clearview::app {

class StatusField : public QLabel {
  public:
    // `minimumWidth`: the least the field shrinks to (pixels), whatever the bar's width.
    StatusField(const QString& objectName, int minimumWidth, QWidget* parent);

    void setFullText(const QString& text);
    // Whether the text is drawn cut (it does not fit the field's width).
    bool isElided() const;

    QSize minimumSizeHint() const override;
    QSize sizeHint() const override;

  protected:
    void paintEvent(QPaintEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;

  private:
    void updateToolTip();
    int minimumWidth_;
};

}  // namespace clearview::app
