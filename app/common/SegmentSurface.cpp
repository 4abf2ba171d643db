#include "app/common/SegmentSurface.h"

#include "core/Error.h"
#include "io/SurfaceExport.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview::app {

Volume segmentSurfaceIndicator(const Study& study, const std::vector<int>& labels) {
    const LabelMap* map =
        study.labelsAsStored ? &*study.labelsAsStored : (study.labels ? &*study.labels : nullptr);
    if (!map)
        throw InputError("a segment's surface needs a label map (--labels FILE)");
    return seg::smoothedIndicator(*map, labels);
}

std::size_t writeSegmentStl(const std::string& path, const Study& study,
                            const std::vector<int>& labels) {
    return io::writeSurfaceStl(path, segmentSurfaceIndicator(study, labels), true);
}

}  // namespace clearview::app
