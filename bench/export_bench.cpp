// Export benchmark (docs/TESTING.md, Benchmarks): an annotated export at 2000x1500 and at 4000x3000
// of the bundled samples (abdomen, head) with skin and bone and the hotspot at the image's centre,
// as the window makes it (the study loaded and shown already): the frame rendered tile by tile
// (app::renderTiled), annotations burnt in, the PNG encoded and written. Each phase is timed; the
// same frame rendered whole (Renderer::renderImage) is timed beside it (once). Medians of three
// interleaved repetitions; the process's CPU time beside the wall time (on a machine shared with
// other work the wall time varies several-fold from run to run, the CPU time far less). Target:
// 4000x3000 in at most 4x the time of 2000x1500.
//   clearview-export-bench OUT.json OUT_DIR
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/common/Annotations.h"
#include "app/common/Export.h"
#include "app/common/LayerData.h"
#include "app/common/PngFile.h"
#include "app/common/Presets.h"
#include "app/common/Study.h"
#include "app/common/StudyDefaults.h"
#include "render/Renderer.h"
#include "render/gl/HeadlessContext.h"

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// CPU time of the whole process (llvmpipe's threads included), ms.
double cpuMs() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
           (u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e3;
}

struct Phases {
    double renderMs = 0, annotateMs = 0, pngMs = 0, wholeMs = 0, cpuMs = 0;
    double totalMs() const { return renderMs + annotateMs + pngMs; }
};

}  // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : "bench-exports.json";
    const std::filesystem::path dir = argc > 2 ? argv[2] : ".";
    try {
        clearview::render::gl::HeadlessContext context;
        nlohmann::ordered_json rows = nlohmann::ordered_json::array();
        std::printf("%-8s %10s %5s %10s %10s %10s %10s %10s %12s\n", "sample", "size", "tiles",
                    "tiles ms", "annotate", "png ms", "export ms", "cpu ms", "whole frame");
        bool allHold = true;
        std::vector<std::string> verdicts;
        for (const std::string sample : {"abdomen", "head"}) {
            const clearview::app::Study study =
                clearview::app::loadStudy(clearview::app::StudyRequest{"", "", "", "", "", sample});
            clearview::render::ViewSettings s = clearview::app::skinBonePreset();
            clearview::app::fitDefaultLayersToStudy(s, study.volume);
            s.radiusMm = clearview::app::defaultRadiusMm(study.volume);
            clearview::render::Renderer r;
            r.setVolume(study.volume);
            r.setViewport(800, 600);
            clearview::app::provideLayerData(r, s, study);
            r.setSettings(s);
            if (const auto hit = r.hotspotAt(400, 300)) {
                s.hasFocusPoint = true;
                s.focusPoint = *hit;
            }
            r.setSettings(s);
            // Interleaved repetitions (the medians): both sizes see the same load on the machine.
            constexpr int kRepeats = 3;
            const std::pair<int, int> sizes[2] = {{2000, 1500}, {4000, 3000}};
            std::vector<Phases> runs[2];
            for (int rep = 0; rep < kRepeats; ++rep)
                for (int i = 0; i < 2; ++i) {
                    const auto [w, h] = sizes[i];
                    Phases p;
                    auto t0 = Clock::now();
                    const double cpu0 = cpuMs();
                    clearview::render::RgbaImage image = clearview::app::renderTiled(r, w, h);
                    p.renderMs = msSince(t0);
                    t0 = Clock::now();
                    clearview::app::burnAnnotations(image, r.camera(), s, study.volume,
                                                    {true, true, false});
                    p.annotateMs = msSince(t0);
                    t0 = Clock::now();
                    const std::string png =
                        (dir / ("export-" + sample + "-" + std::to_string(w) + ".png")).string();
                    clearview::app::writePng(png, image);
                    p.pngMs = msSince(t0);
                    p.cpuMs = cpuMs() - cpu0;
                    if (rep == 0) {
                        r.setViewport(w, h);
                        t0 = Clock::now();
                        (void)r.renderImage();  // the same frame rendered whole, for comparison
                        p.wholeMs = msSince(t0);
                    }
                    runs[i].push_back(p);
                }
            double ms[2] = {0, 0}, cpu[2] = {0, 0};
            for (int i = 0; i < 2; ++i) {
                const auto [w, h] = sizes[i];
                auto med = [&](double Phases::*f) {
                    std::vector<double> v;
                    for (const Phases& p : runs[i])
                        v.push_back(p.*f);
                    std::sort(v.begin(), v.end());
                    return v[v.size() / 2];
                };
                Phases p;
                p.renderMs = med(&Phases::renderMs);
                p.annotateMs = med(&Phases::annotateMs);
                p.pngMs = med(&Phases::pngMs);
                p.cpuMs = med(&Phases::cpuMs);
                p.wholeMs = runs[i].front().wholeMs;
                std::vector<double> totals;
                for (const Phases& q : runs[i])
                    totals.push_back(q.totalMs());
                std::sort(totals.begin(), totals.end());
                ms[i] = totals[totals.size() / 2];
                cpu[i] = p.cpuMs;
                std::printf("%-8s %4dx%-5d %5d %10.0f %10.0f %10.0f %10.0f %10.0f %12.0f\n",
                            sample.c_str(), w, h, int(clearview::app::exportTiles(w, h).size()),
                            p.renderMs, p.annotateMs, p.pngMs, ms[i], p.cpuMs, p.wholeMs);
                rows.push_back({{"sample", sample},
                                {"width", w},
                                {"height", h},
                                {"tiles", clearview::app::exportTiles(w, h).size()},
                                {"tiles_ms", p.renderMs},
                                {"annotate_ms", p.annotateMs},
                                {"png_ms", p.pngMs},
                                {"export_ms", ms[i]},
                                {"export_cpu_ms", p.cpuMs},
                                {"whole_frame_ms", p.wholeMs},
                                {"repeats", kRepeats}});
            }
            rows.back()["cpu_ratio_4000_over_2000"] = cpu[1] / cpu[0];
            const double ratio = ms[1] / ms[0];
            const bool holds = ratio <= 4;
            allHold = allHold && holds;
            char line[160];
            std::snprintf(line, sizeof line,
                          "%s: 4000x3000 / 2000x1500 export time %.2f (CPU time %.2f; target "
                          "<= 4): %s",
                          sample.c_str(), ratio, cpu[1] / cpu[0], holds ? "holds" : "MISSED");
            verdicts.emplace_back(line);
            rows.back()["ratio_4000_over_2000"] = ratio;
        }
        for (const std::string& v : verdicts)
            std::printf("%s\n", v.c_str());
        const nlohmann::ordered_json report{{"exports", rows}, {"holds", allHold}};
        std::ofstream(out) << report.dump(2) << "\n";
    } catch (const std::exception& e) {
        std::fprintf(stderr, "clearview-export-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
