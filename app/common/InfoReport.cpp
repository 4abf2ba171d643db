#include "app/common/InfoReport.h"

#include <algorithm>

#include "core/NoData.h"
#include "segmentation/BitMask.h"
#include "segmentation/LabelOps.h"

namespace clearview::app {

VolumeProbe probeVolume(const Volume& volume, Vec3 lps) {
    double v = 0;
    if (!sampleTrilinear(volume.grid, volume.voxels, volume.grid.lpsToIndex(lps), v))
        return {std::nullopt, "outside the volume"};
    if (inNoData(noDataSlabs(volume), lps))
        return {std::nullopt, "no data"};
    return {v, {}};
}

std::optional<double> probeLps(const Volume& volume, Vec3 lps) {
    return probeVolume(volume, lps).value;
}

nlohmann::ordered_json infoReport(const Study& s, const std::vector<Vec3>& probes) {
    using json = nlohmann::ordered_json;
    const Volume& v = s.volume;
    const Grid& g = v.grid;
    json j;
    j["dims"] = {g.dims[0], g.dims[1], g.dims[2]};
    j["spacing"] = {g.spacing.x, g.spacing.y, g.spacing.z};
    j["origin"] = {g.origin.x, g.origin.y, g.origin.z};
    json dir = json::array();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            dir.push_back(g.direction.m[r][c]);
    j["direction"] = dir;
    j["modality"] = v.study.modality;
    j["series_uid"] = v.study.seriesUid;
    j["study_uid"] = v.study.studyUid;
    j["slices"] = v.study.slices > 0 ? v.study.slices : g.dims[2];
    const auto [lo, hi] = std::minmax_element(v.voxels.begin(), v.voxels.end());
    j["min"] = v.voxels.empty() ? 0 : int(*lo);
    j["max"] = v.voxels.empty() ? 0 : int(*hi);
    j["warnings"] = s.notices;
    // Along the slice normal, as the notices print them: no data, and (--fill-gaps) interpolated.
    json gaps = json::array(), filled = json::array();
    for (const SliceGap& gap : v.gaps)
        (gap.filled ? filled : gaps).push_back({gap.fromMm, gap.toMm});
    j["gaps_mm"] = gaps;
    if (!filled.empty())
        j["interpolated_mm"] = filled;
    j["orientation_known"] = v.orientationKnown;
    j["values"] = showsHounsfield(v) ? "HU" : "not HU";
    j["reconstructions"] = v.reconstructions;
    if (s.labelsAsStored || s.labels) {
        // As stored; segments made on the volume's grid (app/common/MadeSegments.h) that the map
        // as stored lacks (it lies on another grid, or there was none) on the volume's grid.
        json labels = json::array();
        auto add = [&](const LabelMap& map, bool onlyMissing) {
            const auto stats = seg::segmentStats(map);
            const double ml = seg::voxelMl(map.grid);
            for (std::size_t i = 0; i < stats.size(); ++i) {
                if (onlyMissing && s.labelsAsStored && s.labelsAsStored->find(stats[i].value))
                    continue;
                labels.push_back(
                    {{"value", stats[i].value},
                     {"name", map.segments[i].name},
                     {"voxels", stats[i].voxels},
                     {"volume_ml", double(stats[i].voxels) * ml},
                     {"centroid_lps",
                      {stats[i].centroidLps.x, stats[i].centroidLps.y, stats[i].centroidLps.z}}});
            }
        };
        if (s.labelsAsStored)
            add(*s.labelsAsStored, false);
        if (s.labels && !s.made.empty())
            add(*s.labels, true);
        j["labels"] = labels;
    }
    if (!probes.empty()) {
        json list = json::array();
        for (const Vec3& p : probes) {
            const VolumeProbe probe = probeVolume(v, p);
            json entry = {{"lps", {p.x, p.y, p.z}},
                          {"value", probe.value ? json(*probe.value) : json(nullptr)}};
            if (!probe.value)
                entry["reason"] = probe.reason;
            list.push_back(entry);
        }
        j["probes"] = list;
    }
    return j;
}

}  // namespace clearview::app
