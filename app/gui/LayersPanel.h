// The Layers panel: the context and focus layers front to back (add iso, segment, volume or mesh
// layers; remove; reorder; show or hide (the tick); role, shader, iso-value (with the volume's
// histogram), transfer function and colour of the selected one), and the label map's segments
// (app/gui/SegmentList.h: ticking one adds it as a focus layer; its colour and opacity are those of
// the layers that show it alone).
#pragma once

#include <QWidget>

#include "app/common/Study.h"
#include "render/ViewSettings.h"

class QComboBox;
class QDoubleSpinBox;
class QCheckBox;
class QListWidget;
class QPushButton;

namespace clearview::app {

class HistogramSlider;
class SegmentList;

class LayersPanel : public QWidget {
    Q_OBJECT
  public:
    explicit LayersPanel(QWidget* parent = nullptr);

    // Shows these layers (does not emit).
    void setLayers(const std::vector<render::Layer>& layers);
    // The label map's segments for the segment list; null for none.
    void setStudy(const Study* study);
    const std::vector<render::Layer>& layers() const { return layers_; }
    // The selected layer, or -1.
    int selectedLayer() const;

    // Adds a segment (by label value) as a focus layer, as ticking it in the list does.
    void addSegmentLayer(int value);
    // The layer "Mesh file..." adds for a mesh file: a focus, drawn in the Gooch shader.
    static render::Layer meshLayer(const std::string& path);
    // The segment list (the window puts it in a dock of its own).
    SegmentList* segmentList() const { return segmentList_; }

  signals:
    void layersChanged(const std::vector<clearview::render::Layer>& layers);
    // "Mesh file..." chose this file: the window reads it, then adds meshLayer(path).
    void meshFileChosen(const QString& path);

  private:
    void rebuildList();
    void showSelected();
    void edit(const std::function<void(render::Layer&)>& change);
    void commit();
    void syncSegmentChecks();

    std::vector<render::Layer> layers_;
    const Study* study_ = nullptr;
    bool syncing_ = false;

    QListWidget* list_ = nullptr;
    QComboBox* role_ = nullptr;
    QComboBox* shader_ = nullptr;
    QDoubleSpinBox* iso_ = nullptr;
    HistogramSlider* histogram_ = nullptr;
    QComboBox* transfer_ = nullptr;
    QPushButton* color_ = nullptr;
    SegmentList* segmentList_ = nullptr;
    QCheckBox* keepBone_ = nullptr;
    bool hiddenBySegments_ = false;  // the iso focus was hidden when a segment was ticked
};

}  // namespace clearview::app
