// The --info report as JSON (docs/CLI.md, Diagnostics): geometry, metadata, value range, warnings,
// labels with centroids, and HU probes at LPS points. Patient name and ID are never included.
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

#include "app/common/Study.h"

namespace clearview::app {

nlohmann::ordered_json infoReport(const Study& study, const std::vector<Vec3>& probesLps);

// The volume's value at an LPS point (trilinear, HU for CT); empty outside the volume and where
// it holds no data (a gap between slices: core/NoData.h), with the reason.
struct VolumeProbe {
    std::optional<double> value;
    std::string reason;  // "outside the volume" or "no data" when there is no value
};
VolumeProbe probeVolume(const Volume& volume, Vec3 lps);
std::optional<double> probeLps(const Volume& volume, Vec3 lps);

}  // namespace clearview::app
