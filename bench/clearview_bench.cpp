// ClearView's benchmark: camera-move frames (extraction + compositing) and hotspot-move frames
// (compositing only) at 800x600 and 1600x1200 with 2 and 3 layers, on a 512^3 CT and on the GE
// head series; load time of a DICOM series against a plain ITK series read is in the CLI's --info
// path. Prints a table and writes JSON (argv[1], default bench-clearview.json). Figures are medians.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchVolume.h"
#include "io/VolumeReaders.h"
#include "render/OffscreenTarget.h"
#include "render/Renderer.h"
#include "render/gl/HeadlessContext.h"

namespace {

using namespace cv;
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
        const double loadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::printf("load ge-head-tilt-gaps (28 files, resampled to %dx%dx%d): %.0f ms\n", ge.grid.dims[0],
                    ge.grid.dims[1], ge.grid.dims[2], loadMs);
        const Volume cube = bench::makeCube512(data);

        std::printf("%-18s %-10s %6s %12s %12s %8s\n", "volume", "size", "layers", "camera ms", "hotspot ms", "ratio");
        for (const auto& [name, volume] : {std::pair<const char*, const Volume*>{"512^3", &cube}, {"ge-head", &ge}}) {
            render::Renderer r;
            r.setVolume(*volume);
            for (const auto& [w, h] : {std::pair{800, 600}, std::pair{1600, 1200}})
                for (int n : {2, 3}) {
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
                    r.render(target.framebuffer());  // warm-up: shader variants compile on first use
                    r.setTimingEnabled(true);
                    std::vector<double> camera, hotspot, extraction, curvature;
                    for (int f = 1; f <= 5; ++f) {
                        s.camera.azimuthDeg = 15.0 * f;  // orbit about the patient's long axis
                        r.setSettings(s);
                        r.render(target.framebuffer());
                        const auto t = r.lastTimings();
                        camera.push_back(t.extractionMs + t.curvatureMs + t.compositeMs);
                        extraction.push_back(t.extractionMs);  // ray-march, normals, meshes
                        curvature.push_back(t.curvatureMs);
                    }
                    for (int m = 0; m < 20; ++m) {
                        s.focusPoint = s.focusPoint + Vec3{0.5, 0, 0.5};
                        r.setSettings(s);
                        r.render(target.framebuffer());
                        hotspot.push_back(r.lastTimings().compositeMs);
                    }
                    r.setTimingEnabled(false);
                    const double c = median(camera), hs = median(hotspot);
                    std::printf("%-18s %4dx%-5d %6d %12.1f %12.2f %8.1f   (extraction %.0f, curvature %.0f)\n", name,
                                w, h, n, c, hs, c / hs, median(extraction), median(curvature));
                    report.push_back({{"volume", name}, {"width", w}, {"height", h}, {"layers", n},
                                      {"camera_ms", c}, {"hotspot_ms", hs}, {"extraction_ms", median(extraction)},
                                      {"curvature_ms", median(curvature)}});
                }
        }
        std::printf("peak memory: %.0f MB\n", peakRssMb());
        std::ofstream(out) << nlohmann::ordered_json{{"load_ge_ms", loadMs}, {"peak_rss_mb", peakRssMb()},
                                                      {"frames", report}}.dump(2);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "clearview-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
