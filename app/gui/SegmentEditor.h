// The Segment Editor dock: segments made and edited in the window on the study's volume grid, with
// the rules the CLI's --segment-add applies (segmentation/SegmentEditing.h; docs/CLI.md, "Making
// segments"), kept as made segments of the study (app/common/MadeSegments.h) and so usable at once
// as layers, in the Segments dock, with distance importance and the closest approach.
//
// One segment is edited at a time (the working segment: one made in ClearView, or a new one named
// and not yet made, which its first edit makes). The tools:
//   Threshold       the voxels within a value range, previewed live in the slices and in 3D
//   Paint, Erase    a brush of a radius in mm: a disc in the slice's plane (or a sphere), a
//                   sphere on the 3D view's surfaces
//   Grow            the parts of a value range connected to the seeds clicked, previewed
//   Islands         keep the largest, keep the one clicked, remove those under N mL
//   Scissors        a shape drawn over a slice or the 3D view erases (or fills) along the view
//   Logical         add, subtract or intersect another segment
//   Margin, Hollow, Smooth, Fill holes   in mm, on the whole segment
// Masking limits every tool to the voxels inside (or outside) given segments and within a value
// range. Each stroke or applied tool is one step of the window's Edit > Undo (app/gui/
// UndoHistory.h), kept as the voxels it flipped (segmentation/EditHistory.h). Bad input (a seed
// outside the volume or the range, an empty result, a name taken) is said in the dock and changes
// nothing. Values are HU, or the volume's own values where they are not HU (then so labelled).
//
// Files: SegmentEditor.cpp (the widgets), SegmentEditorTools.cpp (the edits, undo),
// SegmentEditorInput.h (the mouse in the views), SegmentEditorPreview.h (the 3D preview).
#pragma once

#include <QWidget>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "app/common/Study.h"
#include "segmentation/BitMask.h"
#include "segmentation/EditHistory.h"
#include "segmentation/SegmentEditing.h"

class QButtonGroup;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSlider;
class QStackedWidget;
class QToolButton;

namespace clearview::app {

class SegmentEditorInput;
class SegmentsController;
class SurfacePreview;
class WindowContext;

class SegmentEditor : public QWidget {
    Q_OBJECT
  public:
    enum class Tool {
        None,
        Threshold,
        Paint,
        Erase,
        Grow,
        Islands,
        Scissors,
        Logical,
        Margin,
        Hollow,
        Smooth,
        FillHoles
    };
    enum class IslandMode { Largest, Clicked, Small };
    enum class ScissorsMode { EraseInside, EraseOutside, FillInside };
    enum class MaskMode { Everywhere, Inside, Outside };

    // In `window`, its steps in the undo history of `segments`, which changes the study's segments.
    SegmentEditor(WindowContext& window, SegmentsController& segments);
    ~SegmentEditor() override;

    // Another study is shown: nothing is being edited, the history starts anew.
    void studyShown();

    Tool tool() const { return tool_; }
    void setTool(Tool tool);
    // The working segment's label value; 0 for the new one named but not made yet, or none.
    int segmentValue() const { return value_; }
    bool hasSegment() const { return value_ > 0 || pendingName_; }
    // The working segment's voxels as they are now (empty without one).
    const seg::BitMask& mask() const;
    // What the slices show for it: the tool's preview, else its voxels.
    const seg::BitMask* shownMask() const;
    std::array<uint8_t, 3> segmentColor() const;

    // The mouse (SegmentEditorInput): a brush stroke is one step, each dab changes the voxels at
    // once (LPS mm, radius mm).
    void beginStroke();
    void dab(const seg::Brush& brush);
    void endStroke();
    bool inStroke() const { return bool(strokeBefore_); }
    double brushRadiusMm() const;
    bool sphereInSlices() const;
    // Grow: a seed where the user clicked (LPS mm); refused with a message outside the volume or
    // outside the range (within the masking).
    void addSeed(Vec3 lps);
    void clearSeeds();
    const std::vector<Vec3>& seeds() const { return seedPoints_; }
    // Islands: keep the one under this point (when the Islands tool keeps the one clicked).
    void keepIslandAt(Vec3 lps);
    bool islandsByClick() const;
    // Scissors: the shape drawn, cut along the view.
    void cut(const seg::ScissorsShape& shape);
    // The current tool's Apply button.
    void apply();

    // What the dock says (a message under the tools); errors are in red.
    QString message() const { return message_; }
    bool messageIsError() const { return messageIsError_; }
    // Figures: the last threshold or grow preview (mask and slice views, ms) and the last undo or
    // redo of a segment step (voxels flipped and the study updated, ms).
    double lastPreviewMs() const { return previewMs_; }
    double lastUndoMs() const { return undoMs_; }
    SegmentEditorInput* input() const { return input_.get(); }
    SurfacePreview* surfacePreview() const { return surface_.get(); }

    // The widgets (the keyboard and tests drive them as a user would).
    QComboBox* segmentBox = nullptr;  // the made segments; data: label value (0: the new one)
    QLineEdit* nameEdit = nullptr;
    QPushButton* newButton = nullptr;
    QLabel* segmentInfo = nullptr;
    QPushButton *showFocusButton = nullptr, *showContextButton = nullptr;
    QCheckBox* distanceImportance = nullptr;
    std::map<Tool, QToolButton*> toolButtons;
    QStackedWidget* pages = nullptr;
    QSlider *thresholdLo = nullptr, *thresholdHi = nullptr;
    QDoubleSpinBox *thresholdLoBox = nullptr, *thresholdHiBox = nullptr;
    QDoubleSpinBox* brushRadius = nullptr;
    QCheckBox* sphereBrush = nullptr;
    QDoubleSpinBox *growLo = nullptr, *growHi = nullptr;
    QPushButton* clearSeedsButton = nullptr;
    QLabel* seedInfo = nullptr;
    QComboBox* islandMode = nullptr;
    QDoubleSpinBox* islandMinMl = nullptr;
    QLabel* islandInfo = nullptr;
    QComboBox* scissorsMode = nullptr;
    QComboBox *logicalOperation = nullptr, *logicalSegment = nullptr;
    QDoubleSpinBox *marginMm = nullptr, *hollowMm = nullptr, *smoothMm = nullptr;
    QComboBox *hollowSide = nullptr, *smoothKind = nullptr;
    QComboBox* maskMode = nullptr;
    QLineEdit* maskSegments = nullptr;
    QPushButton* maskFromList = nullptr;
    QCheckBox* maskRange = nullptr;
    QDoubleSpinBox *maskLo = nullptr, *maskHi = nullptr;
    QPushButton* applyButton = nullptr;
    QLabel* messageLabel = nullptr;

  signals:
    // A step was done, undone or redone (the study shown holds its voxels now).
    void edited();
    // A message was shown in the dock.
    void said(const QString& message, bool error);
    // The preview changed (its mask in the slice views).
    void previewChanged();

  private:
    void buildWidgets();
    QWidget* buildToolPage(Tool tool);
    QWidget* buildMasking();
    void fillSegmentBox();
    void fillLogicalBox();
    void showSegmentInfo();
    void fitValueRanges();
    void say(const QString& text, bool error = false);
    void showOverlay();
    void showAs(bool focus);

    // SegmentEditorTools.cpp: the working segment, the edits and their steps.
    void startNewSegment();
    void chooseSegment(int value);
    seg::BitMask& target();
    seg::BitMask& maskOf(int value);
    // The masking as the core takes it; throws InputError naming a segment the study lacks.
    seg::EditMask editMask();
    // One step: `make` gives the segment's new voxels from its voxels now (before the masking).
    // False with a message when it fails or changes nothing.
    bool edit(const QString& what, const std::function<seg::BitMask(const seg::BitMask&)>& make);
    // The working segment's voxels changed from `before` to target(): made (the first time),
    // the study updated, a step of the history.
    bool record(const QString& what, const seg::BitMask& before);
    void commit(const std::vector<int>& values);
    void undoStep();
    void redoStep();
    void updatePreview();
    void clearPreview();
    std::optional<seg::ValueRange> thresholdRange() const;
    seg::ValueRange growRange() const;
    QString valueText(double v) const;
    QString pointText(Vec3 lps) const;

    WindowContext* window_;
    SegmentsController* segments_;
    Tool tool_ = Tool::None;
    int value_ = 0;
    std::optional<QString> pendingName_;  // the new segment, not made yet
    seg::BitMask pendingMask_;            // its voxels (none until its first edit)
    std::map<int, seg::BitMask> masks_;   // segments edited in this study, as they are now
    seg::EditHistory history_;
    std::optional<seg::BitMask> strokeBefore_;
    std::optional<seg::EditMask> strokeMask_;
    std::optional<seg::BitMask> maskInside_;  // the masking's segments (inverted for Outside)
    std::optional<seg::BitMask> preview_;
    seg::BitMask thresholdScratch_;  // reused by the live preview
    std::vector<Vec3> seedPoints_;
    std::vector<std::array<int, 3>> seedVoxels_;
    QString message_;
    bool messageIsError_ = false;
    double previewMs_ = 0, undoMs_ = 0;
    bool syncing_ = false;
    std::unique_ptr<SegmentEditorInput> input_;
    std::unique_ptr<SurfacePreview> surface_;
    QButtonGroup* toolGroup_ = nullptr;
};

}  // namespace clearview::app
