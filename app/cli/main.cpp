// clearview-render: the ClearView renderer without a window (docs/CLI.md).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/cli/ArchiveCommands.h"
#include "app/cli/Batch.h"
#include "app/cli/CliOptions.h"
#include "app/common/Annotations.h"
#include "app/common/ClosestApproach.h"
#include "app/common/ExitCodes.h"
#include "app/common/Export.h"
#include "app/common/InfoReport.h"
#include "app/common/LayerData.h"
#include "app/common/MemoryPolicy.h"
#include "app/common/Movie.h"
#include "app/common/OutputPolicy.h"
#include "app/common/Presets.h"
#include "app/common/Proximity.h"
#include "app/common/RenderSetup.h"
#include "app/common/SegmentExport.h"
#include "app/common/SegmentSurface.h"
#include "app/common/Session.h"
#include "app/common/SettingsSchema.h"
#include "app/common/SliceImage.h"
#include "app/common/Study.h"
#include "app/common/StudyDefaults.h"
#include "core/AtomicFile.h"
#include "core/Error.h"
#include "core/Text.h"
#include "render/Camera.h"
#include "render/OffscreenTarget.h"
#include "render/PngImage.h"
#include "render/Renderer.h"
#include "render/RendererStartup.h"
#include "render/gl/ProgramCache.h"
#include "segmentation/SignedDistance.h"

namespace {

using namespace clearview;
using json = nlohmann::ordered_json;

double median(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json vec(Vec3 v) {
    return {v.x, v.y, v.z};
}

// Distances in the JSON keep their full value (scripts compute with them) and say how finely
// they are known: precision_mm, the step the window prints them in (app/common/Proximity.h).
json closestJson(const app::ClosestApproach& c) {
    return {{"distance_mm", c.distanceMm},
            {"precision_mm", c.stepMm},
            {"lps_a", vec(c.lpsA)},
            {"lps_b", vec(c.lpsB)}};
}

Progress terminalProgress() {
    if (!isatty(STDERR_FILENO))
        return {};
    return [last = -1](double f) mutable {
        const int pct = int(std::lround(f * 100));
        if (pct != last) {
            std::fprintf(stderr, "\rloading %3d%%%s", pct, pct >= 100 ? "\n" : "");
            last = pct;
        }
        return true;
    };
}

// The focus point for the final image: --hotspot-lps, --hotspot X,Y (the focus hit there), or by
// default the focus hit under the image's centre. Without a focus hit the context stays opaque.
void placeHotspot(const app::CliOptions& o, render::Renderer& r, render::ViewSettings& s) {
    if (o.hotspotLps) {
        s.hasFocusPoint = true;
        s.focusPoint = *o.hotspotLps;
        return;
    }
    const int x = o.hotspotPixel ? (*o.hotspotPixel)[0] : o.width / 2;
    const int y = o.hotspotPixel ? (*o.hotspotPixel)[1] : o.height / 2;
    r.setSettings(s);
    if (const auto hit = r.hotspotAt(x, y)) {
        s.hasFocusPoint = true;
        s.focusPoint = *hit;
    } else if (o.hotspotPixel) {
        std::cerr << "note: no surface under pixel (" << x << "," << y
                  << "); the context stays opaque\n";
    }
}

// Wall-clock laps between the phases of the first image (--timing: "phases_ms").
class PhaseClock {
  public:
    double lap() {
        const auto t = std::chrono::steady_clock::now();
        const double ms = std::chrono::duration<double, std::milli>(t - last_).count();
        last_ = t;
        return ms;
    }

  private:
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

json runTiming(const app::CliOptions& o, render::Renderer& r, const render::ViewSettings& base,
               GLuint fbo) {
    // One untimed frame first: the GL driver compiles its shader variants at first use.
    PhaseClock firstFrame;
    r.setSettings(base);
    r.render(fbo);
    glFinish();
    const double firstFrameMs = firstFrame.lap();
    r.setTimingEnabled(true);
    std::vector<double> extract, composite;
    const int frames = std::max(o.frames, 1);
    for (int f = 1; f <= frames; ++f) {
        render::ViewSettings s = base;
        s.camera.azimuthDeg += 360.0 * f / frames;  // the last frame is the requested view again
        r.setSettings(s);
        r.render(fbo);
        const render::PassTimings t = r.lastTimings();
        extract.push_back(t.frameMs() - t.compositeMs);  // every pass before compositing
        composite.push_back(t.compositeMs);
    }
    // Hotspot moves: focus points on a circle around the centre, found before timing starts.
    r.setSettings(base);
    std::vector<Vec3> points;
    for (int m = 0; m < o.hotspotFrames; ++m) {
        const double a = 6.283185307179586 * m / std::max(o.hotspotFrames, 1);
        const int x = int(o.width * (0.5 + 0.25 * std::cos(a)));
        const int y = int(o.height * (0.5 + 0.25 * std::sin(a)));
        points.push_back(r.hotspotAt(x, y).value_or(base.focusPoint));
    }
    std::vector<double> hotspot;
    for (const Vec3& p : points) {
        render::ViewSettings s = base;
        s.hasFocusPoint = true;
        s.focusPoint = p;
        r.setSettings(s);
        r.render(fbo);
        hotspot.push_back(r.lastTimings().compositeMs);
    }
    r.setTimingEnabled(false);
    r.setSettings(base);
    json j;
    j["width"] = o.width;
    j["height"] = o.height;
    j["layers"] = base.layers.size();
    j["extract_ms"] = median(extract);
    j["composite_ms"] = median(hotspot.empty() ? composite : hotspot);
    j["frames"] = frames;
    j["hotspot_frames"] = o.hotspotFrames;
    j["first_frame_ms"] = firstFrameMs;
    return j;
}

// The signed distance fields of the focus segment layers, for the proximity figures.
std::vector<std::pair<std::string, seg::SignedDistanceField>> focusDistanceFields(
    const render::ViewSettings& s, const app::Study& study) {
    std::vector<std::pair<std::string, seg::SignedDistanceField>> fields;
    if (!study.labels)
        return fields;
    std::optional<seg::LabelExtents> extents;  // one pass over the map for all of them
    seg::Scratch scratch;
    for (const render::Layer& l : s.layers)
        if (l.role == render::LayerRole::Focus && l.source == render::LayerSource::Segment) {
            if (!extents)
                extents = seg::labelExtents(*study.labels);
            fields.emplace_back(l.name,
                                seg::signedDistance(*study.labels, *extents, l.segments, scratch));
        }
    return fields;
}

json runMeasures(const app::CliOptions& o, render::Renderer& r, const render::ViewSettings& s,
                 const std::vector<std::pair<std::string, seg::SignedDistanceField>>& fields) {
    // Distances to the focus segments' surfaces from the first context hit, the one every
    // proximity figure gives (app/common/Proximity.h): how close the structure is in any
    // direction, not only along the normal or view. Every figure as fine as the voxels allow.
    const double step = app::distanceStepMm(r.grid());
    auto mm = [](const std::optional<double>& d) { return d ? json(*d) : json(nullptr); };
    json list = json::array();
    for (const auto& px : o.measures) {
        const render::PixelProbe p = r.probe(px[0], px[1]);
        std::optional<double> nearest;
        std::string nearestName;
        for (std::size_t i = 0; i < p.layers.size(); ++i) {
            if (!p.layers[i].hit || s.layers[i].role != render::LayerRole::Context)
                continue;
            if (p.layers[i].onCut)
                break;  // a cut face is no surface of the patient: no figure
            for (const auto& [name, f] : fields)
                if (const auto d = app::distanceToSegment(f, p.layers[i].lps);
                    d && (!nearest || *d < *nearest)) {
                    nearest = *d;
                    nearestName = name;
                }
            break;  // the first context surface the ray meets
        }
        json layers = json::array();
        for (std::size_t i = 0; i < p.layers.size(); ++i) {
            const render::Layer& l = s.layers[i];
            layers.push_back({{"role", render::toString(l.role)},
                              {"spec", app::layerSpec(l)},
                              {"hit_lps", p.layers[i].hit ? vec(p.layers[i].lps) : json(nullptr)},
                              {"on_cut", p.layers[i].hit && p.layers[i].onCut}});
        }
        list.push_back({{"pixel", {px[0], px[1]}},
                        {"layers", layers},
                        {"normal_distance_mm", mm(p.normalDistanceMm)},
                        {"view_distance_mm", mm(p.viewDistanceMm)},
                        {"nearest_focus_mm", mm(nearest)},
                        {"nearest_focus", nearest ? json(nearestName) : json(nullptr)},
                        {"precision_mm", step}});
    }
    return list;
}

// --slice: the plane asked for (docs/CLI.md, "Slices for reports"), on the slice's voxels where
// it runs along a voxel axis. Throws InputError when the study has no such slice or point.
app::SlicePlane requestedSlicePlane(const app::CliOptions& o, const Volume& volume) {
    const app::CliOptions::SliceRequest& r = *o.slice;
    const Grid& grid = volume.grid;
    // Without an index or a point: through the hotspot (--hotspot-lps, or the session's), else
    // through the volume's centre.
    const Vec3 through = r.lps ? *r.lps : o.hotspotLps ? *o.hotspotLps : grid.centerLps();
    app::SlicePlane axes;
    if (r.orientation == app::SliceOrientation::Oblique) {
        // Facing the camera, as the window's oblique view faces the 3D view's.
        const render::CameraFrame c = render::makeCamera(o.view.camera, grid, 100, 100);
        axes = app::makeObliquePlane(through, c.forward, c.right, -c.up, grid, 1, 1);
    } else {
        axes = app::makeSlicePlane(r.orientation, through, grid, 1, 1);
    }
    app::SlicePlane p =
        o.sizeGiven ? (r.orientation == app::SliceOrientation::Oblique
                           ? app::makeObliquePlane(through, axes.normal, axes.right, axes.down,
                                                   grid, o.width, o.height)
                           : app::makeSlicePlane(r.orientation, through, grid, o.width, o.height))
                    : app::voxelSizedPlane(axes, through, grid);
    const std::string what = "--slice " + r.text;
    if (r.index) {
        const app::SliceIndex s = app::sliceIndexOf(p, grid, app::kSliceNumberTiltDeg);
        if (s.axis < 0)
            throw InputError(what + ": the volume's slices lie more than " +
                             std::to_string(int(app::kSliceNumberTiltDeg)) + " degrees off the " +
                             app::orientationName(r.orientation) +
                             " plane, so it has no slice numbers there: give an LPS point");
        if (*r.index >= s.count)
            throw InputError(what + ": the volume has " + std::to_string(s.count) + " " +
                             app::orientationName(r.orientation) + " slices (0 to " +
                             std::to_string(s.count - 1) + ")");
        Vec3 idx = grid.lpsToIndex(p.centre);
        idx[s.axis] = *r.index;
        p.centre = p.centre + p.normal * dot(grid.indexToLps(idx) - p.centre, p.normal);
    } else {
        const auto [lo, hi] = app::extentAlong(grid, p.normal);
        const double at = dot(through, p.normal), tol = 1e-3;
        if (at < lo - tol || at > hi + tol)
            throw InputError(what + ": the point lies outside the volume (its " +
                             app::orientationName(r.orientation) + " planes run from " +
                             formatNumber(std::round(lo * 10) / 10) + " to " +
                             formatNumber(std::round(hi * 10) / 10) + " mm along the normal)");
    }
    return app::snappedToSlice(p, grid);
}

// --slice: the slice view's image as the window draws it (app/common/SliceImage.h), the segments
// over it with --labels, the orientation letters with --annotate; `described` says what it shows
// ("axial 58/112, MIP 20 mm, W 400 L 40").
render::RgbaImage sliceImage(const app::CliOptions& o, const app::Study& study,
                             std::string& described) {
    const Volume& volume = study.volume;
    const app::SlicePlane p = requestedSlicePlane(o, volume);
    const app::SliceSamples samples = app::sampleSlice(volume, p, o.slab);
    render::RgbaImage image = app::sliceGreyImage(samples, o.sliceWindow, o.sliceLevel);
    if (study.labels) {
        const app::SliceViewState& views = o.sessionRead.sliceViews;
        std::vector<int> labelAt = app::sliceLabelValues(*study.labels, p);
        for (std::size_t i = 0; i < labelAt.size(); ++i)
            if (samples.kind[i] != app::SliceSample::Data)
                labelAt[i] = 0;  // no colour over no data or outside
        app::overlaySegments(image, labelAt, study.labels->segments, views.overlayOpacity,
                             views.overlayOutline);
    }
    if (o.annotate) {
        render::CameraFrame seen;  // the letters of the plane as seen (app/common/Annotations.h)
        seen.right = p.right;
        seen.up = -p.down;
        app::burnAnnotations(image, seen, o.view, volume, {true, false, o.annotatePatient, false});
    }
    const app::SliceIndex s = app::sliceIndexOf(p, volume.grid, app::kSliceNumberTiltDeg);
    described = app::orientationName(o.slice->orientation);
    if (s.axis >= 0 && o.slice->orientation != app::SliceOrientation::Oblique)
        described += " " + std::to_string(s.index + 1) + "/" + std::to_string(s.count);
    else
        described += " through " + formatNumber(std::round(p.centre.x * 10) / 10) + "," +
                     formatNumber(std::round(p.centre.y * 10) / 10) + "," +
                     formatNumber(std::round(p.centre.z * 10) / 10) + " mm";
    if (o.slab.thick()) {
        const std::size_t n = app::slabOffsetsMm(p, volume.grid, o.slab).size();
        described += ", " + app::slabText(o.slab) + " (" + std::to_string(n) + " samples)";
    }
    described += ", W " + formatNumber(o.sliceWindow) + " L " + formatNumber(o.sliceLevel);
    return image;
}

int run(const std::vector<std::string>& args) {
    app::CliOptions parsed = app::parseCommandLine(args);
    if (app::runArchiveCommands(parsed))  // --find, --study (app/cli/ArchiveCommands.h)
        return app::kExitSuccess;
    const app::CliOptions& o = parsed;
    if (o.help) {
        std::cout << app::usageText();
        return app::kExitSuccess;
    }
    if (o.batch)  // many studies, each job a child process of this program (app/cli/Batch.h)
        return app::runBatch(*o.batch);
    PhaseClock clock;
    // A context first when an image is to be made: the GPU's limits decide, before the volume
    // texture is allocated, whether the volume must be reduced.
    // --slice: a slice image, without GL.
    const bool slicing = o.slice.has_value();
    const bool rendering = !o.info && !slicing &&
                           (!o.outPng.empty() || !o.dicomSc.empty() || !o.movie.empty() ||
                            o.timing || !o.measures.empty() || !o.sessionOut.empty());
    // The renderer itself (its programs) is made on a worker thread while the study is read.
    std::optional<render::RendererStartup> startup;
    const render::gl::ProgramCacheStats programsBefore =
        render::gl::ProgramCache::instance().stats();
    // Without an image to make, nothing is reduced: --info reports the volume as stored.
    app::VolumeTarget fitTo;
    if (rendering) {
        // The layers a frame draws (a session's hidden ones are not): their images are made on
        // the worker too.
        const auto layers = std::count_if(o.view.layers.begin(), o.view.layers.end(),
                                          [](const render::Layer& l) { return l.visible; });
        startup.emplace(render::RendererStartup::Frame{o.width, o.height, int(layers)});
        fitTo.limits.maxTextureSize = startup->maxVolumeTextureSize();
        fitTo.limits.textureInMainMemory = startup->texturesInMainMemory();
        fitTo.limits.budgetBytes =
            o.volumeBudgetBytes ? o.volumeBudgetBytes : app::defaultVolumeBudgetBytes();
        // The volume's texture is allocated on the worker while the voxels are decoded. (Reading
        // before the context exists was slower: the two threads' page faults and mappings contend.)
        fitTo.expectVolume = [&](const app::VolumeDims& dims) { startup->reserveVolume(dims); };
    }
    const double glStartMs = clock.lap();
    const app::Study study = app::loadStudy(o.study, terminalProgress(), fitTo);
    const double readMs = clock.lap();
    if (!study.seriesChoice.empty())
        std::cerr << study.seriesChoice << "\n";
    for (const std::string& n : study.notices)
        std::cerr << "notice: " << n << "\n";
    // --info with --save-segments or --export-seg writes those too, and reports once they are.
    const bool segmentFiles = !o.saveSegments.empty() || !o.exportSeg.empty();
    if (o.info && !segmentFiles) {
        std::cout << app::infoReport(study, o.probes).dump(2) << "\n";
        return app::kExitSuccess;
    }
    // Every output of the run is staged and checked now, before the work, and made visible
    // together at the end, only when all of them were written (app/common/OutputPolicy.h).
    if ((rendering || slicing) && !o.dicomSc.empty() && study.volume.study.files.empty())
        throw InputError(
            "--dicom-sc files the image into the source study: the input must be a DICOM series");
    OutputFiles outputs(
        o.force, app::runInputs(o.study, &study, o.view, {{o.sessionIn, "the session file"}}));
    if (rendering || slicing) {
        if (!o.outPng.empty())
            outputs.stage(o.outPng, "--out");
        if (!o.dicomSc.empty())
            outputs.stage(o.dicomSc, "--dicom-sc");
    }
    if (rendering) {
        if (!o.movie.empty())
            outputs.stage(o.movie, "--movie");
        if (!o.sessionOut.empty())
            outputs.stage(o.sessionOut, "--save-session");
    }
    for (const auto& [segment, file] : o.stlExports)
        outputs.stage(file, "--export-stl");
    if (!o.saveSegments.empty())
        outputs.stage(o.saveSegments, "--save-segments");
    if (!o.exportSeg.empty())
        outputs.stage(o.exportSeg, "--export-seg");
    std::vector<std::string> wrote;  // said once every output is in place
    // Every segment, those made by --segment-add with them (app/common/SegmentExport.h).
    if (!o.saveSegments.empty()) {
        outputs.write(o.saveSegments,
                      [&](const std::string& tmp) { app::saveStudySegments(tmp, study); });
        wrote.push_back(o.saveSegments);
    }
    if (!o.exportSeg.empty()) {
        outputs.write(o.exportSeg, [&](const std::string& tmp) {
            const std::string note = app::exportStudySegmentation(tmp, study);
            if (!note.empty())
                std::cerr << "notice: " << o.exportSeg << ": " << note << "\n";
        });
        wrote.push_back(o.exportSeg);
    }
    for (const auto& [segment, file] : o.stlExports) {
        // The segment's surface on the label map's own grid (app/common/SegmentSurface.h).
        render::ViewSettings one;
        render::Layer layer;
        layer.source = render::LayerSource::Segment;
        layer.name = segment;
        one.layers = {layer};
        app::resolveSegmentLayers(one, study);
        std::size_t triangles = 0;
        outputs.write(file, [&](const std::string& tmp) {
            triangles = app::writeSegmentStl(tmp, study, one.layers[0].segments);
        });
        wrote.push_back(file + " (" + std::to_string(triangles) + " triangles)");
    }
    // --closest: where the segment comes closest; with an image the hotspot goes there.
    const std::optional<app::ClosestApproach> closest =
        o.closest.empty() ? std::nullopt
                          : std::optional(app::closestApproach(study, o.view, o.closest));
    if (closest && !rendering)
        std::cout << json{{"closest", closestJson(*closest)}}.dump(2) << "\n";
    if (slicing) {
        // Made before any output is written: a slice the study does not have writes nothing.
        std::string described;
        const render::RgbaImage image = sliceImage(o, study, described);
        std::cerr << "slice: " << described << "\n";
        if (!o.outPng.empty()) {
            outputs.write(o.outPng, [&](const std::string& tmp) { app::writePng(tmp, image); });
            wrote.push_back(o.outPng);
        }
        if (!o.dicomSc.empty()) {
            outputs.write(o.dicomSc, [&](const std::string& tmp) {
                const std::string view =
                    std::string(app::orientationName(o.slice->orientation)) +
                    (o.slab.thick() ? " " + app::slabText(o.slab) : std::string());
                const std::string note = app::exportSliceCapture(tmp, image, study, view, described,
                                                                 o.annotatePatient, true);
                if (!note.empty())
                    std::cerr << "notice: " << o.dicomSc << ": " << note << "\n";
            });
            wrote.push_back(o.dicomSc);
        }
    }
    if (!rendering) {
        outputs.commit();
        for (const std::string& w : wrote)
            std::cerr << "wrote " << w << "\n";
        app::sendArchiveCapture(o);  // --send: the DICOM Segmentation to the archive
        if (o.info)
            std::cout << app::infoReport(study, o.probes).dump(2) << "\n";
        return app::kExitSuccess;
    }

    render::ViewSettings s = o.view;
    std::vector<bool> colorGiven = o.layerColorGiven, isDefault = o.layerIsDefault;
    if (!o.preset.empty()) {
        // The preset picks its focus from this study's segments; what the command line set stands.
        app::Session given{o.study, s, o.width, o.height};
        app::Session preset = given;
        preset.view = app::applyPreset(o.preset, study, s);
        for (const app::SettingRow& r : app::settingsSchema())
            if (r.get && std::find(o.settingsGiven.begin(), o.settingsGiven.end(), r.key) !=
                             o.settingsGiven.end())
                r.set(preset, r.get(given));
        s = preset.view;
        colorGiven.assign(s.layers.size(), true);  // the preset's colours, fitted already
        isDefault.assign(s.layers.size(), false);
    }
    // Layers a session keeps hidden are not drawn (their colour flags go with them).
    for (std::size_t i = s.layers.size(); i-- > 0;)
        if (!s.layers[i].visible) {
            s.layers.erase(s.layers.begin() + long(i));
            for (std::vector<bool>* flags : {&colorGiven, &isDefault})
                if (i < flags->size())
                    flags->erase(flags->begin() + long(i));
        }
    isDefault.resize(s.layers.size(), false);
    // The preset's skin and bone where this study has them (its values fitted where not HU).
    app::fitDefaultLayersToStudy(s, study.volume, isDefault);
    app::resolveSegmentLayers(s, study, colorGiven);
    double fitMs = clock.lap();
    render::Renderer& renderer = startup->renderer();
    const render::gl::ProgramCacheStats programsMade = render::gl::ProgramCache::instance().stats();
    const double rendererMs = clock.lap();  // what the worker had left to do
    renderer.setVolume(study.volume);
    renderer.setViewport(o.width, o.height);
    app::provideLayerData(renderer, s, study);
    fitMs += clock.lap();
    if (!o.radiusGiven)
        s.radiusMm = app::defaultRadiusMm(study.volume);
    if (!o.distanceScaleGiven && o.preset.empty() &&
        s.importance != render::ImportanceMode::Curvature) {
        renderer.setSettings(s);
        s.distanceScaleMm = app::measuredDistanceScaleMm(renderer, s.distanceScaleMm);
    }
    if (closest) {
        s.hasFocusPoint = true;
        s.focusPoint = closest->hotspotLps;
    } else {
        placeHotspot(o, renderer, s);
    }
    renderer.setSettings(s);

    render::OffscreenTarget target(o.width, o.height);
    json report;
    // --timing: the image's frame is the pick and the timing's first, untimed frame (what a plain
    // run draws). Its timed frames move the camera, so the frame below draws the view once more.
    std::optional<double> timedFrameMs;
    if (o.timing) {
        const double pickMs = clock.lap();
        report = runTiming(o, renderer, s, target.framebuffer());
        timedFrameMs = pickMs + report["first_frame_ms"].get<double>();
    }
    if (o.timing && study.tableRemoval)
        report["remove_table_ms"] = study.tableRemoval->seconds * 1000;
    if (closest)
        report["closest"] = closestJson(*closest);
    renderer.render(target.framebuffer());
    glFinish();  // the frame drawn, not only queued: its time is the first frame's
    const double drawMs = clock.lap();  // with --timing: its frames and the view drawn again
    const double frameMs = timedFrameMs.value_or(drawMs);
    if (!o.measures.empty()) {
        const auto fields = focusDistanceFields(s, study);
        report["measures"] = runMeasures(o, renderer, s, fields);
        // Inside the hotspot: the closest the context surface comes to a focus segment.
        std::vector<std::pair<std::string, const seg::SignedDistanceField*>> refs;
        refs.reserve(fields.size());
        for (const auto& [name, f] : fields)
            refs.emplace_back(name, &f);
        if (const auto c = app::closestFocusInHotspot(study, s, refs))
            report["hotspot_closest"] = {{"mm", c->mm},
                                         {"precision_mm", app::distanceStepMm(study.volume.grid)},
                                         {"context_lps", vec(c->contextLps)},
                                         {"focus", c->focus}};
        else
            report["hotspot_closest"] = nullptr;
    }

    // --annotate-legend: the focus segments' volumes on the label map's own grid.
    const std::vector<app::LegendEntry> legend =
        o.annotateLegend && study.labels
            ? app::legendEntries(s, study.labelsAsStored ? *study.labelsAsStored : *study.labels)
            : std::vector<app::LegendEntry>{};
    if (!o.outPng.empty() || !o.dicomSc.empty()) {
        render::RgbaImage image = target.read();
        if (const GLenum err = glGetError(); err != GL_NO_ERROR)
            throw GraphicsError("rendering failed (GL error " + std::to_string(err) + ")");
        const app::AnnotationOptions annotations =
            o.annotate
                ? app::AnnotationOptions{true, true, o.annotatePatient, o.annotateHeader, legend}
                : app::AnnotationOptions{false, false, false, false};
        if (o.annotate)
            app::burnAnnotations(image, renderer.camera(), s, study.volume, annotations);
        if (!o.outPng.empty()) {
            outputs.write(o.outPng, [&](const std::string& tmp) { app::writePng(tmp, image); });
            wrote.push_back(o.outPng);
        }
        if (!o.dicomSc.empty()) {
            outputs.write(o.dicomSc, [&](const std::string& tmp) {
                const std::string note =
                    app::exportSecondaryCapture(tmp, image, study, s, annotations, true);
                if (!note.empty())
                    std::cerr << "notice: " << o.dicomSc << ": " << note << "\n";
            });
            wrote.push_back(o.dicomSc);
        }
    }
    if (!o.movie.empty()) {
        // The orbit from the final image's view, the hotspot where it was placed.
        const int frames = o.frames ? o.frames : app::kDefaultMovieFrames;
        const bool tty = isatty(STDERR_FILENO);
        // --movie-hotspot follow: each frame's hotspot as placeHotspot() puts the final image's.
        json followed = json::array();
        std::function<std::optional<Vec3>(const render::ViewSettings&)> follow;
        if (o.movieFollow)
            follow = [&](const render::ViewSettings& frame) {
                renderer.setSettings(frame);
                const std::optional<Vec3> hit = renderer.hotspotAt(o.width / 2, o.height / 2);
                followed.push_back(hit ? vec(*hit) : vec(frame.focusPoint));
                return hit;
            };
        outputs.write(o.movie, [&](const std::string& tmp) {
            app::writeOrbitMovie(
                tmp, o.width, o.height, frames, s, study.volume,
                {o.annotate, o.annotate, o.annotatePatient, o.annotateHeader, legend},
                [&](const render::ViewSettings& frame) {
                    renderer.setSettings(frame);
                    renderer.render(target.framebuffer());
                    render::RgbaImage image = target.read();
                    if (const GLenum err = glGetError(); err != GL_NO_ERROR)
                        throw GraphicsError("rendering the movie failed (GL error " +
                                            std::to_string(err) + ")");
                    return image;
                },
                [&, last = -1](double f) mutable {
                    const int done = int(std::lround(f * frames));
                    if (tty && done != last)
                        std::fprintf(stderr, "\rmovie frame %d/%d%s", done, frames,
                                     done >= frames ? "\n" : "");
                    last = done;
                    return true;
                },
                follow);
        });
        if (o.movieFollow)
            report["movie_hotspots_lps"] = followed;
        renderer.setSettings(s);
        wrote.push_back(o.movie + " (" + std::to_string(frames) + " frames)");
    }
    if (!o.sessionOut.empty()) {
        app::Session session = o.sessionRead;  // the slice views as the session read had them
        session.study = o.study;
        session.view = s;  // the hotspot as placed, so the session reproduces these pixels
        session.width = o.width;
        session.height = o.height;
        outputs.write(o.sessionOut,
                      [&](const std::string& tmp) { app::writeSession(tmp, session, true); });
        wrote.push_back(o.sessionOut);
    }
    outputs.commit();
    if (o.timing) {
        // The first image phase by phase on the main thread's path: GL start (waiting for the
        // context, then for the renderer made meanwhile), read, fit (the preset to the study,
        // segments' fields), upload (upload_hidden: the texture's allocation on the worker,
        // behind the read), brick maxima, program building (from source or the cache;
        // compile_hidden of it on the worker, behind the read), first frame (the driver's lazy
        // shader work included), encode (read back + PNG). total: the path's wall clock.
        const render::gl::ProgramCacheStats p = render::gl::ProgramCache::instance().stats();
        const double hiddenPrograms = programsMade.compileMs + programsMade.loadMs -
                                      programsBefore.compileMs - programsBefore.loadMs;
        const double framePrograms =
            p.compileMs + p.loadMs - programsMade.compileMs - programsMade.loadMs;
        const render::SetupTimings up = renderer.setupTimings();
        const double encodeMs = clock.lap();
        json phases;
        phases["gl_start"] = glStartMs + rendererMs;
        phases["read"] = readMs;
        phases["fit"] = std::max(fitMs - up.uploadMs - up.brickMaximaMs, 0.0);
        phases["upload"] = up.uploadMs;
        phases["upload_hidden"] = startup->reserveMs();
        phases["brick_maxima"] = up.brickMaximaMs;
        phases["compile"] = hiddenPrograms + framePrograms;
        phases["compile_hidden"] = hiddenPrograms;
        phases["first_frame"] = std::max(frameMs - framePrograms, 0.0);
        phases["encode"] = encodeMs;
        phases["total"] = glStartMs + readMs + fitMs + rendererMs + frameMs + encodeMs;
        report["phases_ms"] = phases;
        report["programs"] = {{"compiled", p.compiled - programsBefore.compiled},
                              {"from_cache", p.loaded - programsBefore.loaded},
                              {"cache_rejected", p.rejected - programsBefore.rejected},
                              {"cache_folder", render::gl::ProgramCache::instance().folder()}};
    }
    for (const std::string& w : wrote)
        std::cerr << "wrote " << w << "\n";
    app::sendArchiveCapture(o);  // --send: the Secondary Capture and DICOM-SEG to the archive
    if (!report.is_null())
        std::cout << report.dump(2) << "\n";
    return app::kExitSuccess;
}

}  // namespace

int main(int argc, char** argv) {
    clearview::app::reuseFreedMemory();       // app/common/MemoryPolicy.h: fewer page faults
    clearview::removeTemporariesOnSignals();  // an interrupted run leaves no temporary behind
    clearview::app::setUpRender();  // the program cache folder, render's diagnostics on stderr
    try {
        return run(std::vector<std::string>(argv + 1, argv + argc));
    } catch (const UsageError& e) {
        std::cerr << "clearview-render: " << e.what() << "\n";
        return clearview::app::kExitUsage;
    } catch (const InputError& e) {
        std::cerr << "clearview-render: " << e.what() << "\n";
        return clearview::app::kExitInput;
    } catch (const OutputError& e) {
        std::cerr << "clearview-render: " << e.what() << "\n";
        return clearview::app::kExitInput;
    } catch (const GraphicsError& e) {
        std::cerr << "clearview-render: graphics failure: " << e.what() << "\n";
        return clearview::app::kExitGraphics;
    } catch (const std::exception& e) {
        std::cerr << "clearview-render: " << e.what() << "\n";
        return clearview::app::kExitInput;
    }
}
