// Whether a CT-like volume's values are Hounsfield units, and where air, fat, soft tissue and the
// skin lie when they are not: a volume stored as bytes (0-255, often a window of the HU clipped at
// both ends) or as unrescaled stored values. Teaching and web volumes are often stored so. The
// default levels (skin -500 HU, bone 200 HU, the body's -500 HU for table removal) are then placed
// in the volume's own values. Pure algorithm on our Volume.
//
// The rule (docs/RENDERING.md, "Values that are not HU"):
//  - a volume is in HU unless fewer than 0.05 % of its voxels lie at or below -800 (no air near
//    -1000 HU: outside the body, in the lungs or the bowel) and none lies below -200 (an 8-bit or
//    unsigned store); a DICOM series of another modality (MR, PET) is not in HU either;
//  - otherwise the histogram (smoothed over 1 % of its range) gives two landmarks: air, its lowest
//    peak, or its lowest value where that one value holds more than 5 % of the voxels (a floor:
//    a window clipped below, air and lung and often fat at its floor; but where no voxel near
//    the slices' centres holds it, the padding outside the field of view, left out); and soft
//    tissue, the highest peak above air below the bone tail that lies not far above the heaviest
//    peak (peaks of under 5 % of the heaviest's weight left out, and a clipped ceiling; fat and
//    soft tissue lie close, contrast-filled blood and dense bone far above);
//  - values map to HU linearly through air (-1000) and soft tissue (40 HU); a window clipped at
//    both ends (a floor and a ceiling: its floor holds fat, lung and air alike, so it is no air)
//    maps through soft tissue (40 HU) and the ceiling, taken as 1000 HU; the bone at 200 HU;
//  - the skin lies midway from air to the first peak above it (fat where there is fat; above a
//    real air peak only a peak at least halfway to soft tissue counts, not lung or noise), as
//    -500 HU lies between air and fat; without such a peak, at -500 HU.
// Measured: bytes of (HU + 1024) / 8 of the abdomen sample give air 4 (-992 HU) and soft tissue
// 132 (32 HU); the LIDC chest (bytes of a window: floor at 0, ceiling at 255) skin 10, soft
// tissue 19, bone 60, where its ribs are whole (they break up from about 100).
#pragma once

#include <string>

#include "core/Volume.h"

namespace clearview::seg {

ValueScale fitValueScale(const Volume& volume);

// "values are not Hounsfield units (air at about 0, soft tissue at about 125): the default layers
// and table removal are fitted to them": the warning for a volume fitValueScale found not in HU.
std::string valueScaleNotice(const ValueScale& scale);

}  // namespace clearview::seg
