// Load benchmark (docs/TESTING.md, Benchmarks): a 512x512x141 CT series, written at benchmark time
// from the Philips phantom's slices, read (a) by ClearView (folder scan through DCMTK, header
// checks, slice geometry, GDCM decoding) and (b) by a plain ITK ImageSeriesReader over the same
// files, each in its own child process, alternating, several times. Prints median wall times, their
// ratio (target at most 0.7) and our peak memory over the volume's bytes (target at most 1.5), each
// with "holds" or "MISSED"; writes JSON.
//   clearview-load-bench [OUT.json] [SERIES_DIR] [SHARED_DATA]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageSeriesReader.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchSeries.h"
#include "BenchVolume.h"
#include "io/VolumeReaders.h"

namespace {

namespace fs = std::filesystem;
using clearview::bench::median;

constexpr int kSlices = 141;
constexpr double kTargetRatio = 0.7;   // our read / ITK's series read
constexpr double kTargetMemory = 1.5;  // peak memory while loading / the volume's bytes

struct Run {
    double ms = 0;
    double peakMb = 0, baseMb = 0;
};

double maxRssMb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;
}

// Runs `load` in a child; the child reports its wall time and peak memory through a pipe. (A fork
// running our own code, not a program: core/Process.h is for programs.)
template <typename F>
Run inChild(F load) {
    int fd[2];
    if (pipe(fd) != 0)
        throw std::runtime_error("pipe");
    const pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        Run r;
        r.baseMb = maxRssMb();
        const auto t0 = std::chrono::steady_clock::now();
        load();
        r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                   .count();
        r.peakMb = maxRssMb();
        (void)!write(fd[1], &r, sizeof r);
        _exit(0);
    }
    close(fd[1]);
    Run r;
    const bool ok = read(fd[0], &r, sizeof r) == ssize_t(sizeof r);
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!ok || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error("a load failed");
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : "bench-load.json";
    const fs::path dir = argc > 2 ? argv[2] : "bench-series-512x512x141";
    const std::string shared = argc > 3 ? argv[3] : CLEARVIEW_SHARED_DATA;
    try {
        clearview::bench::writePhantomSeries(dir, shared, {kSlices});
        auto ours = [&] {
            const clearview::Volume v = clearview::io::readDicomSeries(dir.string(), "");
            if (v.grid.dims[2] != kSlices)
                _exit(2);
        };
        auto itkPlain = [&] {
            using Image = itk::Image<int16_t, 3>;
            auto names = itk::GDCMSeriesFileNames::New();
            names->SetInputDirectory(dir.string());
            auto reader = itk::ImageSeriesReader<Image>::New();
            reader->SetImageIO(itk::GDCMImageIO::New());
            reader->SetFileNames(names->GetInputFileNames());
            reader->Update();
            if (reader->GetOutput()->GetLargestPossibleRegion().GetSize()[2] != kSlices)
                _exit(2);
        };
        std::vector<double> oursMs, itkMs, oursMb;
        for (int i = 0; i < 5; ++i) {  // alternating, so that both see the same cache and load
            const Run a = inChild(ours), b = inChild(itkPlain);
            oursMs.push_back(a.ms);
            oursMb.push_back(a.peakMb - a.baseMb);
            itkMs.push_back(b.ms);
        }
        const double volumeMb = 512.0 * 512 * kSlices * 2 / (1 << 20);
        const double o = median(oursMs), p = median(itkMs), m = median(oursMb);
        auto verdict = [](bool ok) { return ok ? "holds" : "MISSED"; };
        std::printf(
            "load 512x512x%d series (%d files): ClearView %.0f ms, plain ITK ImageSeriesReader "
            "%.0f ms, ratio %.2f (target <= %.1f): %s\n",
            kSlices, kSlices, o, p, o / p, kTargetRatio, verdict(o / p <= kTargetRatio));
        std::printf(
            "ClearView peak memory while loading: %.0f MB = %.2f x the volume's %.0f MB (target "
            "<= %.1f): %s\n",
            m, m / volumeMb, volumeMb, kTargetMemory, verdict(m / volumeMb <= kTargetMemory));
        std::ofstream(out) << nlohmann::ordered_json{
            {"slices", kSlices},
            {"clearview_ms", o},
            {"itk_ms", p},
            {"ratio", o / p},
            {"peak_mb", m},
            {"volume_mb", volumeMb},
            {"memory_ratio",
             m / volumeMb}}.dump(2);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "clearview-load-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
