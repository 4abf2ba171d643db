// Large-study benchmark (docs/TESTING.md, Benchmarks): a 512x512x3000 CT series (1.5 GB of voxels),
// written at benchmark time from the Philips phantom's slices into the build folder and kept there,
// rendered by `clearview-render --dicom DIR --out x.png` with the default volume budget and with a
// smaller one. Each run is a child process; its peak memory (ru_maxrss of the child, the kernel's
// VmHWM) is compared with the budget (target: at most 1.5x). The baseline is the same program
// rendering the bundled head sample (512x512x28, 14 MB of voxels): GL, llvmpipe and the libraries.
//   clearview-large-bench OUT.json SERIES_DIR CLEARVIEW_RENDER [SHARED_DATA]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchSeries.h"
#include "core/Process.h"

namespace {

namespace fs = std::filesystem;

constexpr int kSlices = 3000;
constexpr double kSliceMm = 0.3;

struct Run {
    double seconds = 0;
    double peakMb = 0;  // the child's ru_maxrss (VmHWM)
    int status = -1;
    std::string err, out;
};

// Runs the program with `args` as a child (stderr to a file, stdout to the file and ".out") and
// takes its peak memory from wait4.
Run runChild(const std::vector<std::string>& args, const fs::path& errFile) {
    const auto t0 = std::chrono::steady_clock::now();
    const clearview::ChildEnd end =
        clearview::runProcess(args, {.out = clearview::ChildStream::file(errFile.string() + ".out"),
                                     .err = clearview::ChildStream::file(errFile.string())});
    Run r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peakMb = end.peakRssKb / 1024.0;
    r.status = end.status();
    std::ifstream in(errFile);
    r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::ifstream out(errFile.string() + ".out");
    r.out.assign(std::istreambuf_iterator<char>(out), std::istreambuf_iterator<char>());
    return r;
}

std::string noticeOf(const std::string& err) {
    const auto at = err.find("shown averaged");
    if (at == std::string::npos)
        return "";
    // The sentence from "the volume", without the "notice: " the program puts before it.
    const auto begin = err.rfind("the volume", at), end = err.find('\n', at);
    return err.substr(begin == std::string::npos ? at : begin,
                      end == std::string::npos ? std::string::npos
                                               : end - (begin == std::string::npos ? at : begin));
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: clearview-large-bench OUT.json SERIES_DIR CLEARVIEW_RENDER\n");
        return 2;
    }
    const std::string out = argv[1];
    const fs::path dir = argv[2];
    const std::string exe = argv[3];
    const std::string shared = argc > 4 ? argv[4] : CLEARVIEW_SHARED_DATA;
    try {
        const auto t0 = std::chrono::steady_clock::now();
        if (clearview::bench::writePhantomSeries(dir, shared, {kSlices, kSliceMm, 0, true}))
            std::printf(
                "wrote the 512x512x%d series in %.0f s\n", kSlices,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        const fs::path work = fs::path(out).parent_path() / "bench-large-work";
        fs::create_directories(work);
        const std::string png = (work / "large.png").string();
        const fs::path err = work / "stderr.txt";
        const Run base = runChild({exe, "--sample", "head", "--out", png, "--force"}, err);
        if (base.status != 0)
            throw std::runtime_error("the baseline run failed: " + base.err);
        const Run info = runChild({exe, "--dicom", dir.string(), "--info"}, err);
        nlohmann::ordered_json runs = nlohmann::ordered_json::array();
        std::printf("%-10s %10s %10s %12s %10s %14s\n", "budget MB", "wall s", "peak MB",
                    "peak/budget", "target", "verdict");
        bool allHold = true;
        for (const int budgetMb : {0, 512}) {
            std::vector<std::string> args{exe, "--dicom", dir.string(), "--out",
                                          png, "--force", "--timing"};
            if (budgetMb > 0) {
                args.emplace_back("--volume-budget");
                args.push_back(std::to_string(budgetMb));
            }
            const Run r = runChild(args, err);
            if (r.status != 0)
                throw std::runtime_error("rendering the series failed: " + r.err);
            const double budget = budgetMb > 0 ? budgetMb : 2048;
            const double ratio = r.peakMb / budget;
            const bool holds = ratio <= 1.5;
            allHold = allHold && holds;
            std::printf("%-10.0f %10.1f %10.0f %12.2f %10s %14s\n", budget, r.seconds, r.peakMb,
                        ratio, "<= 1.5", holds ? "holds" : "MISSED");
            // The phases clearview-render reports (--timing): reading the series (and reducing it
            // slab by slab) and uploading it.
            double readMs = -1, uploadMs = -1;
            try {
                const auto timing = nlohmann::json::parse(r.out);
                readMs = timing.at("phases_ms").value("read", -1.0);
                uploadMs = timing.at("phases_ms").value("upload", -1.0);
            } catch (const std::exception&) {
            }
            std::printf("  read %.1f s, upload %.1f s (clearview-render --timing)\n", readMs / 1e3,
                        uploadMs / 1e3);
            const std::string notice = noticeOf(r.err);
            std::printf("  notice: %s\n", notice.empty() ? "(none)" : notice.c_str());
            runs.push_back({{"budget_mb", budget},
                            {"wall_s", r.seconds},
                            {"peak_mb", r.peakMb},
                            {"peak_over_budget", ratio},
                            {"read_ms", readMs},
                            {"upload_ms", uploadMs},
                            {"holds", holds},
                            {"notice", notice}});
        }
        std::printf("read alone (--info, the volume as stored): %.1f s, peak %.0f MB\n",
                    info.seconds, info.peakMb);
        std::printf("baseline (the head sample, 14 MB of voxels): %.1f s, peak %.0f MB\n",
                    base.seconds, base.peakMb);
        const nlohmann::ordered_json report{{"dims", {512, 512, kSlices}},
                                            {"volume_mb", 512.0 * 512 * kSlices * 2 / (1 << 20)},
                                            {"read_s", info.seconds},
                                            {"read_peak_mb", info.peakMb},
                                            {"baseline_peak_mb", base.peakMb},
                                            {"runs", runs},
                                            {"holds", allHold}};
        std::ofstream(out) << report.dump(2) << "\n";
    } catch (const std::exception& e) {
        std::fprintf(stderr, "clearview-large-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
