// ClearView's benchmark: camera-move frames (every pass) and hotspot-move frames (compositing only,
// of the pixels the hotspot's sphere covers; and for comparison compositing every pixel) at
// 800x600 and 1600x1200 with 2 and 3 layers, on a 512^3 CT, the same CT at
// 64^3 and the GE head series; compositing the same sphere on the 512^3 and the 64^3 side by side
// (it must not depend on the volume); then a 512x512x2000 CT
// uploaded and rendered. Series loading is bench/load_bench.cpp. Prints a table and writes JSON
// (argv[1], default bench-clearview.json). Figures are medians.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchVolume.h"
#include "io/VolumeReaders.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/gl/HeadlessContext.h"
#include "segmentation/VolumeFit.h"

namespace {

using namespace clearview;
using bench::median;

render::ViewSettings layers(int count) {
    render::ViewSettings s = render::skinBonePreset();
    if (count == 3) {
        render::Layer mid = s.layers[0];
        mid.isoHu = -100;
        mid.shader = render::SurfaceShader::Gooch;
        s.layers.insert(s.layers.begin() + 1, mid);
    }
    return s;
}

double peakRssMb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;
}

// Compositing against the volume's size: the 512^3 CT and its 64^3 copy at 800x600 with 2 layers,
// the same focus point (where the 512^3's surface is hit at the centre), radius and hotspot path,
// so that the sphere covers the same pixels in both; the two renderers' moves interleaved, so
// that a change of the machine's load falls on both. Returns the median composite times in ms.
std::pair<double, double> compositingBySize(const Volume& large, const Volume& small) {
    constexpr int kW = 800, kH = 600;
    render::OffscreenTarget target(kW, kH);
    render::Renderer a, b;
    a.setVolume(large);
    b.setVolume(small);
    render::ViewSettings s = layers(2);
    s.radiusMm = 0.15 * large.grid.diagonalMm();
    a.setViewport(kW, kH);
    a.setSettings(s);
    if (const auto hit = a.focusHitAt(kW / 2, kH / 2)) {
        s.hasFocusPoint = true;
        s.focusPoint = *hit;
    }
    b.setViewport(kW, kH);
    for (render::Renderer* r : {&a, &b}) {
        r->setSettings(s);
        r->render(target.framebuffer());
        r->setTimingEnabled(true);
    }
    std::vector<double> ta, tb;
    for (int m = 0; m < 30; ++m) {
        s.focusPoint = s.focusPoint + Vec3{0.5, 0, 0.5};
        for (auto [r, times] : {std::pair{&a, &ta}, std::pair{&b, &tb}}) {
            r->setSettings(s);
            r->render(target.framebuffer());
            times->push_back(r->lastTimings().compositeMs);
        }
    }
    return {median(ta), median(tb)};
}

}  // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : "bench-clearview.json";
    const std::string data = argc > 2 ? argv[2] : CLEARVIEW_SHARED_DATA;
    nlohmann::ordered_json report = nlohmann::ordered_json::array();
    try {
        render::gl::HeadlessContext context;
        std::printf("ClearView on %s\n", context.description().c_str());

        const auto t0 = std::chrono::steady_clock::now();
        const Volume ge = bench::loadGeHead(data);
        const double loadMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        std::printf("load ge-head-tilt-gaps (28 files, resampled to %dx%dx%d): %.0f ms\n",
                    ge.grid.dims[0], ge.grid.dims[1], ge.grid.dims[2], loadMs);
        const Volume cube = bench::makeCube512(data);
        // The same CT at 64^3 (8 x 8 x 8 blocks averaged): compositing must not depend on the
        // volume.
        const Volume small = seg::downsample(cube, {8, 8, 8});

        std::printf("%-18s %-10s %6s %12s %12s %8s\n", "volume", "size", "layers", "camera ms",
                    "hotspot ms", "ratio");
        // CLEARVIEW_BENCH_QUICK=1: the 512^3 at 800x600 with 2 layers alone (profiling).
        const bool quick = std::getenv("CLEARVIEW_BENCH_QUICK") != nullptr;
        for (const auto& [name, volume] : {std::pair<const char*, const Volume*>{"512^3", &cube},
                                           {"64^3", &small},
                                           {"ge-head", &ge}}) {
            if (quick && volume != &cube)
                continue;
            render::Renderer r;
            r.setProxiesEnabled(std::getenv("CLEARVIEW_BENCH_NO_PROXIES") == nullptr);
            r.setVolume(*volume);
            for (const auto& [w, h] : {std::pair{800, 600}, std::pair{1600, 1200}})
                for (int n : {2, 3}) {
                    if (quick && (w != 800 || n != 2))
                        continue;
                    render::OffscreenTarget target(w, h);
                    r.setViewport(w, h);
                    render::ViewSettings s = layers(n);
                    s.radiusMm = 0.15 * volume->grid.diagonalMm();
                    r.setSettings(s);
                    if (const auto hit = r.focusHitAt(w / 2, h / 2)) {
                        s.hasFocusPoint = true;
                        s.focusPoint = *hit;
                    }
                    r.setSettings(s);
                    r.render(
                        target.framebuffer());  // warm-up: shader variants compile on first use
                    r.setTimingEnabled(true);
                    std::vector<double> camera, hotspot, whole, extraction, curvature;
                    for (int f = 1; f <= 5; ++f) {
                        s.camera.azimuthDeg = 15.0 * f;  // orbit about the patient's long axis
                        r.setSettings(s);
                        r.render(target.framebuffer());
                        const auto t = r.lastTimings();
                        camera.push_back(t.frameMs());
                        extraction.push_back(t.extractionMs);  // ray-march, normals, meshes
                        curvature.push_back(t.curvatureMs);
                    }
                    for (int m = 0; m < 20; ++m) {
                        s.focusPoint = s.focusPoint + Vec3{0.5, 0, 0.5};
                        r.setSettings(s);
                        r.render(target.framebuffer());
                        hotspot.push_back(r.lastTimings().compositeMs);
                    }
                    // Compositing every pixel (a change of the border strength redoes the whole
                    // frame; a hotspot move redoes only the pixels its sphere covers).
                    const double border = s.border;
                    for (int m = 0; m < 10; ++m) {
                        s.border = border + 0.01 * (m % 2 + 1);
                        r.setSettings(s);
                        r.render(target.framebuffer());
                        whole.push_back(r.lastTimings().compositeMs);
                    }
                    s.border = border;
                    r.setTimingEnabled(false);
                    const double c = median(camera), hs = median(hotspot), all = median(whole);
                    std::printf(
                        "%-18s %4dx%-5d %6d %12.1f %12.2f %8.1f   (extraction %.0f, curvature "
                        "%.0f; "
                        "whole-frame composite %.2f ms)\n",
                        name, w, h, n, c, hs, c / hs, median(extraction), median(curvature), all);
                    report.push_back({{"volume", name},
                                      {"width", w},
                                      {"height", h},
                                      {"layers", n},
                                      {"camera_ms", c},
                                      {"hotspot_ms", hs},
                                      {"whole_composite_ms", all},
                                      {"extraction_ms", median(extraction)},
                                      {"curvature_ms", median(curvature)}});
                }
        }
        if (quick)
            return 0;
        const auto [h512, h64] = compositingBySize(cube, small);
        std::printf(
            "compositing at 800x600, 2 layers, the same focus point and hotspot path: 512^3 %.2f "
            "ms, 64^3 %.2f ms: they differ by %.0f %% (target < 20 %%)\n",
            h512, h64, 100 * std::abs(h512 - h64) / std::max(h512, h64));

        // A large study: 512 x 512 x 2000 (1000 MB of 16-bit voxels), within the GPU's limits and
        // the 2 GB budget, uploaded whole and rendered.
        double largeUploadMs = 0, largeCameraMs = 0, largeHotspotMs = 0;
        {
            const Volume tall = bench::makeTallVolume(data, 2000);
            const seg::VolumeFit fit = seg::planVolumeFit(
                tall.grid, {render::Renderer::maxVolumeTextureSize(), std::size_t(2) << 30});
            render::Renderer r;
            const auto u0 = std::chrono::steady_clock::now();
            r.setVolume(tall);
            largeUploadMs =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - u0)
                    .count();
            render::OffscreenTarget target(800, 600);
            r.setViewport(800, 600);
            render::ViewSettings s = layers(2);
            s.radiusMm = 0.15 * tall.grid.diagonalMm();
            r.setSettings(s);
            if (const auto hit = r.focusHitAt(400, 300)) {
                s.hasFocusPoint = true;
                s.focusPoint = *hit;
            }
            r.setSettings(s);
            r.render(target.framebuffer());
            r.setTimingEnabled(true);
            s.camera.azimuthDeg = 20;
            r.setSettings(s);
            r.render(target.framebuffer());
            largeCameraMs = r.lastTimings().frameMs();
            s.focusPoint = s.focusPoint + Vec3{1, 0, 1};
            r.setSettings(s);
            r.render(target.framebuffer());
            largeHotspotMs = r.lastTimings().compositeMs;
            std::printf(
                "512x512x2000 (%s): upload %.0f ms, camera move %.0f ms, hotspot move %.1f ms at "
                "800x600\n",
                fit.reduced() ? "reduced" : "whole, no reduction needed", largeUploadMs,
                largeCameraMs, largeHotspotMs);
        }
        std::printf("peak memory: %.0f MB\n", peakRssMb());
        std::ofstream(out) << nlohmann::ordered_json{
            {"load_ge_ms", loadMs},
            {"peak_rss_mb", peakRssMb()},
            {"compositing_512_ms", h512},
            {"compositing_64_ms", h64},
            {"large_512x512x2000",
             {{"upload_ms", largeUploadMs},
              {"camera_ms", largeCameraMs},
              {"hotspot_ms", largeHotspotMs}}},
            {"frames", report}}.dump(2);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "clearview-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
