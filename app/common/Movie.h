// Orbit movies of a view, for reports and teaching: the camera turns once about the patient's
// superior axis (the azimuth from the view's own through 360 degrees, the last frame one step
// short of a full turn so that the movie loops), the hotspot staying at its point in the patient.
// Written as H.264 in MP4 through FFmpeg's libraries (libavformat, libavcodec with libx264,
// libswscale), at kMovieFps frames a second. Shared by the window and the CLI.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>

#include "app/common/Annotations.h"
#include "core/Volume.h"
#include "render/PngImage.h"
#include "render/ViewSettings.h"

namespace clearview::app {

inline constexpr int kMovieFps = 24;
inline constexpr int kDefaultMovieFrames = 72;  // 3 seconds, a turn every 5 degrees
inline constexpr int kMaxMovieFrames = 3600;

// Frame `frame` (0 .. frames-1) of the orbit: `view` with its azimuth turned by 360 frame/frames
// degrees.
render::ViewSettings orbitFrame(const render::ViewSettings& view, int frame, int frames);

// Throws UsageError saying why a movie of width x height pixels and `frames` frames cannot be made
// (H.264 in 4:2:0 needs even sides; at most kMaxMovieFrames frames).
void checkMovieRequest(int width, int height, int frames);

// One MP4 file being written. Frames are straight-alpha RGBA over `background` (0..1 RGB).
class MovieWriter {
  public:
    // Throws OutputError when the file cannot be opened or no H.264 encoder is available.
    MovieWriter(const std::string& path, int width, int height, int fps = kMovieFps);
    ~MovieWriter();  // a movie not finished is left incomplete: write to a temporary path
    MovieWriter(const MovieWriter&) = delete;
    MovieWriter& operator=(const MovieWriter&) = delete;

    void addFrame(const render::RgbaImage& image, const std::array<float, 3>& background);
    void finish();  // flushes the encoder and writes the MP4 index; throws OutputError

  private:
    struct State;
    std::unique_ptr<State> state_;
};

// The orbit of `view` as a movie of `frames` frames, width x height pixels, written to `path`
// (a temporary: see OutputPolicy's writeOutput). `renderFrame` renders one frame's settings at
// that size; annotations are burnt into each frame as asked (their letters turn with the camera).
// `progress` gets the fraction done and returns false to cancel: Cancelled is thrown.
void writeOrbitMovie(
    const std::string& path, int width, int height, int frames, const render::ViewSettings& view,
    const Volume& volume, const AnnotationOptions& annotations,
    const std::function<render::RgbaImage(const render::ViewSettings&)>& renderFrame,
    const std::function<bool(double)>& progress = {});

}  // namespace clearview::app
