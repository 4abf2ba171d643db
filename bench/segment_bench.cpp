// Segment preparation benchmark (docs/TESTING.md, Benchmarks): per segment, our smoothed indicator
// and signed distance field beside ITK's own filters on the same crop in one run
// (DiscreteGaussianImageFilter with our per-axis variance, in voxels;
// SignedMaurerDistanceMapImageFilter with the spacing, on our field's crop: the box grown by the
// same 40 mm within the map), alternating, several times, both on every core; the STL surface of
// each (flying edges and writing, io::writeSurfaceStl). Then ten segments of a 512x512x600 label
// map (the abdomen sample's map resampled by nearest label, made here) prepared as the window
// prepares them (one pass for every label's box, then indicator and distance per segment, one
// seg::Scratch for all ten) beside the largest of the ten prepared alone from the map (its own pass
// and Scratch included).
//   clearview-segment-bench [OUT.json] [SAMPLES_DIR]
#include <itkDiscreteGaussianImageFilter.h>
#include <itkImage.h>
#include <itkMultiThreaderBase.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchVolume.h"
#include "core/Parallel.h"
#include "io/SurfaceExport.h"
#include "io/VolumeReaders.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SignedDistance.h"
#include "segmentation/SmoothedIndicator.h"

namespace {

namespace fs = std::filesystem;
using clearview::bench::median;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double timeMs(const std::function<void()>& f) {
    const auto t0 = Clock::now();
    f();
    return msSince(t0);
}

// The crop the indicator is smoothed on (the box grown by 4 voxels), as ours makes it.
struct Crop {
    std::array<int, 3> start, dims;
};
Crop indicatorCrop(const clearview::seg::IndexBox& b, int margin) {
    Crop c;
    for (int a = 0; a < 3; ++a) {
        c.start[a] = b.lo[a] - margin;
        c.dims[a] = b.hi[a] - b.lo[a] + 1 + 2 * margin;
    }
    return c;
}
Crop distanceCrop(const clearview::Grid& map, const clearview::seg::IndexBox& b, double marginMm) {
    const clearview::seg::FieldCrop f = clearview::seg::distanceFieldCrop(map, b, marginMm);
    return {f.start, f.dims};
}

template <typename T>
typename itk::Image<T, 3>::Pointer itkImage(const std::vector<uint8_t>& mask, const Crop& c,
                                            const clearview::Vec3& spacing) {
    using Image = itk::Image<T, 3>;
    auto image = Image::New();
    typename Image::RegionType region;
    typename Image::SizeType size;
    for (unsigned a = 0; a < 3; ++a)
        size[a] = itk::SizeValueType(c.dims[a]);
    region.SetSize(size);
    image->SetRegions(region);
    const double sp[3] = {spacing.x, spacing.y, spacing.z};
    image->SetSpacing(sp);
    image->Allocate();
    T* p = image->GetBufferPointer();
    for (std::size_t n = 0; n < mask.size(); ++n)
        p[n] = T(mask[n]);
    return image;
}

double itkGaussianMs(const std::vector<uint8_t>& mask, const Crop& c,
                     const clearview::Vec3& spacing, const clearview::seg::IndexBox& b,
                     double sigma) {
    auto image = itkImage<float>(mask, c, spacing);
    using Filter = itk::DiscreteGaussianImageFilter<itk::Image<float, 3>, itk::Image<float, 3>>;
    auto filter = Filter::New();
    typename Filter::ArrayType variance;
    for (unsigned a = 0; a < 3; ++a) {
        const double s = std::min(sigma, (b.hi[a] - b.lo[a] + 1) / 4.0);  // as ours narrows it
        variance[a] = s * s;
    }
    filter->SetVariance(variance);
    filter->SetUseImageSpacing(false);  // in voxels, as ours
    filter->SetMaximumKernelWidth(64);
    filter->SetInput(image);
    return timeMs([&] { filter->Update(); });
}

double itkMaurerMs(const std::vector<uint8_t>& mask, const Crop& c,
                   const clearview::Vec3& spacing) {
    auto image = itkImage<uint8_t>(mask, c, spacing);
    using Filter =
        itk::SignedMaurerDistanceMapImageFilter<itk::Image<uint8_t, 3>, itk::Image<float, 3>>;
    auto filter = Filter::New();
    filter->SetUseImageSpacing(true);
    filter->SetSquaredDistance(false);
    filter->SetInsideIsPositive(false);
    filter->SetBackgroundValue(0);
    filter->SetInput(image);
    return timeMs([&] { filter->Update(); });
}

std::string cropText(const Crop& c) {
    return std::to_string(c.dims[0]) + "x" + std::to_string(c.dims[1]) + "x" +
           std::to_string(c.dims[2]);
}

// Ours beside ITK for one segment: medians of `reps` alternating runs.
nlohmann::json compareSegment(const clearview::LabelMap& map,
                              const clearview::seg::LabelExtents& extents, const std::string& name,
                              int value, int reps, const fs::path& stlDir) {
    const std::vector<int> labels{value};
    const clearview::seg::IndexBox box = clearview::seg::segmentBounds(map, extents, labels);
    const Crop smoothCrop = indicatorCrop(box, 4);
    const Crop distCrop = distanceCrop(map.grid, box, 40);
    const std::vector<uint8_t> smoothMask =
        clearview::seg::cropIndicator(map, labels, smoothCrop.start, smoothCrop.dims);
    const std::vector<uint8_t> distMask =
        clearview::seg::cropIndicator(map, labels, distCrop.start, distCrop.dims);
    std::vector<double> ours, itkS, oursD, itkD, stl;
    clearview::Volume indicator;
    for (int r = 0; r < reps; ++r) {
        ours.push_back(
            timeMs([&] { indicator = clearview::seg::smoothedIndicator(map, extents, labels); }));
        itkS.push_back(itkGaussianMs(smoothMask, smoothCrop, map.grid.spacing, box, 1.0));
        oursD.push_back(
            timeMs([&] { (void)clearview::seg::signedDistance(map, extents, labels); }));
        itkD.push_back(itkMaurerMs(distMask, distCrop, map.grid.spacing));
    }
    std::size_t triangles = 0;
    const std::string stlPath = (stlDir / (name + ".stl")).string();
    for (int r = 0; r < std::max(1, reps / 2); ++r)
        stl.push_back(
            timeMs([&] { triangles = clearview::io::writeSurfaceStl(stlPath, indicator, true); }));
    fs::remove(stlPath);
    return {{"segment", name},
            {"label", value},
            {"voxels", extents[std::size_t(value)].voxels},
            {"smooth_crop", cropText(smoothCrop)},
            {"distance_crop", cropText(distCrop)},
            {"smooth_ms", median(ours)},
            {"itk_smooth_ms", median(itkS)},
            {"distance_ms", median(oursD)},
            {"itk_distance_ms", median(itkD)},
            {"stl_ms", median(stl)},
            {"stl_triangles", triangles}};
}

// The abdomen sample's map resampled by nearest label onto 512x512x600 voxels over its extent.
clearview::LabelMap largeMap(const clearview::LabelMap& map) {
    clearview::Grid g = map.grid;
    const std::array<int, 3> dims{512, 512, 600};
    for (int a = 0; a < 3; ++a)
        g.spacing[a] = map.grid.spacing[a] * (map.grid.dims[a] - 1) / double(dims[a] - 1);
    g.dims = dims;
    return clearview::seg::resampleNearest(map, g);
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::string out = argc > 1 ? argv[1] : "bench-segments.json";
        const fs::path samples = argc > 2 ? fs::path(argv[2]) : fs::path(CLEARVIEW_SAMPLE_DIR);
        const int cores = clearview::workerThreads();
        itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(cores);
        std::cerr << "segment bench: " << cores << " threads for ours and for ITK\n";
        clearview::LabelMap map =
            clearview::io::readLabelMap((samples / "abdomen/labels.nii.gz").string());
        clearview::io::applyLabelNames(map, (samples / "abdomen/label-names.tsv").string());
        const fs::path stlDir = fs::temp_directory_path() / "clearview-segment-bench";
        fs::create_directories(stlDir);

        // 1. The Organs preset's seven organs on the abdomen sample (what the window prepares).
        nlohmann::json report;
        report["threads"] = cores;
        report["abdomen_grid"] = {map.grid.dims[0], map.grid.dims[1], map.grid.dims[2]};
        std::vector<double> extentsMs;
        clearview::seg::LabelExtents extents;
        for (int r = 0; r < 5; ++r)
            extentsMs.push_back(timeMs([&] { extents = clearview::seg::labelExtents(map); }));
        report["abdomen_extents_ms"] = median(extentsMs);
        nlohmann::json organs = nlohmann::json::array();
        for (const char* name : {"liver", "spleen", "kidney_left", "kidney_right", "pancreas",
                                 "gallbladder", "stomach"}) {
            for (const clearview::Segment& s : map.segments)
                if (s.name == name) {
                    std::cerr << "  abdomen " << name << "\n";
                    organs.push_back(compareSegment(map, extents, name, s.value, 7, stlDir));
                }
        }
        report["abdomen"] = organs;

        // 2. Ten segments of a 512x512x600 map, two sets: ten abdominal organs a surgeon ticks
        // (the preset's seven, the aorta, the inferior vena cava, the portal and splenic vein),
        // and the ten labels with the most voxels (the colon's box spans the abdomen).
        const auto t0 = Clock::now();
        const clearview::LabelMap large = largeMap(map);
        report["large_made_ms"] = msSince(t0);
        report["large_grid"] = {large.grid.dims[0], large.grid.dims[1], large.grid.dims[2]};
        std::vector<double> passMs;
        clearview::seg::LabelExtents largeExtents;
        for (int r = 0; r < 3; ++r)
            passMs.push_back(timeMs([&] { largeExtents = clearview::seg::labelExtents(large); }));
        report["large_extents_ms"] = median(passMs);
        std::vector<const clearview::Segment*> organTen, largestTen;
        for (const char* name :
             {"liver", "spleen", "kidney_left", "kidney_right", "pancreas", "gallbladder",
              "stomach", "aorta", "inferior_vena_cava", "portal_vein_and_splenic_vein"})
            for (const clearview::Segment& s : large.segments)
                if (s.name == name && largeExtents[std::size_t(s.value)].voxels > 0)
                    organTen.push_back(&s);
        for (const clearview::Segment& s : large.segments)
            if (largeExtents[std::size_t(s.value)].voxels > 0)
                largestTen.push_back(&s);
        auto voxels = [&](const clearview::Segment* s) {
            return largeExtents[std::size_t(s->value)].voxels;
        };
        std::sort(largestTen.begin(), largestTen.end(),
                  [&](const clearview::Segment* a, const clearview::Segment* b) {
                      return voxels(a) > voxels(b);
                  });
        largestTen.resize(std::min<std::size_t>(10, largestTen.size()));
        nlohmann::json sets = nlohmann::json::array();
        for (const auto& [setName, set] :
             {std::pair{"organs", &organTen}, std::pair{"largest", &largestTen}}) {
            std::cerr << "  512x512x600: ten " << setName << "\n";
            // "One of them": the one with the most voxels, prepared alone from the map as the
            // window prepares a first segment (the pass over the map included).
            const clearview::Segment* one =
                *std::max_element(set->begin(), set->end(),
                                  [&](const clearview::Segment* a, const clearview::Segment* b) {
                                      return voxels(a) < voxels(b);
                                  });
            // Timed before the ten and again after them, and the quicker taken: the first
            // large fields of a process also pay for the kernel's first huge pages.
            auto prepareOne = [&] {
                return timeMs([&] {
                    const clearview::seg::LabelExtents e = clearview::seg::labelExtents(large);
                    clearview::seg::Scratch scratch;
                    (void)clearview::seg::smoothedIndicator(large, e, {one->value}, scratch);
                    (void)clearview::seg::signedDistance(large, e, {one->value}, scratch);
                });
            };
            const double oneBefore = prepareOne();
            // All ten as the window prepares them: one pass, then each segment.
            nlohmann::json each = nlohmann::json::array();
            const auto start = Clock::now();
            const clearview::seg::LabelExtents e = clearview::seg::labelExtents(large);
            clearview::seg::Scratch scratch;
            for (const clearview::Segment* s : *set) {
                const double smooth = timeMs([&] {
                    (void)clearview::seg::smoothedIndicator(large, e, {s->value}, scratch);
                });
                const double dist = timeMs(
                    [&] { (void)clearview::seg::signedDistance(large, e, {s->value}, scratch); });
                each.push_back({{"segment", s->name},
                                {"voxels", voxels(s)},
                                {"smooth_ms", smooth},
                                {"distance_ms", dist}});
            }
            const double tenMs = msSince(start);
            const double oneMs = std::min(oneBefore, prepareOne());
            sets.push_back({{"set", setName},
                            {"segments", each},
                            {"one", one->name},
                            {"one_ms", oneMs},
                            {"ten_ms", tenMs}});
        }
        report["large_sets"] = sets;
        // The liver of the big map beside ITK (once each: the crops are large).
        for (const clearview::Segment* s : organTen)
            if (s->name == "liver") {
                std::cerr << "  512x512x600: liver beside ITK\n";
                report["large_compare"] =
                    compareSegment(large, largeExtents, s->name, s->value, 1, stlDir);
            }
        fs::remove_all(stlDir);
        std::ofstream(out) << report.dump(2) << "\n";
        std::cerr << "wrote " << out << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "clearview-segment-bench: " << e.what() << "\n";
        return 1;
    }
}
