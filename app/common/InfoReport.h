// The --info report of ../shared/CLI.md as JSON: geometry, metadata, value range, warnings,
// labels with centroids, and HU probes at LPS points. Patient name and ID are never included.
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

#include "app/common/Study.h"

namespace cv::app {

nlohmann::ordered_json infoReport(const Study& study, const std::vector<Vec3>& probesLps);

// The volume's value at an LPS point (trilinear, HU for CT); empty outside the volume.
std::optional<double> probeLps(const Volume& volume, Vec3 lps);

}  // namespace cv::app
