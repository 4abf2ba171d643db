// Burnt-in annotations for exported images (PNG, DICOM Secondary Capture): the patient directions
// at the image edges (A/P/L/R/S/I, from the camera), a scale bar in mm at the depth of the hotspot
// (or of the volume's centre), and only when asked the patient ID. Drawn with a small built-in
// bitmap font scaled to the image, white on a dark outline, so the CLI needs no font library.
#pragma once

#include <array>
#include <string>

#include "io/data/Volume.h"
#include "render/Camera.h"
#include "render/PngImage.h"

namespace cv::app {

struct AnnotationOptions {
    bool orientation = true;
    bool scaleBar = true;
    bool patientId = false;  // patient data: only when asked
};

// The letters at the left, right, top and bottom edges of an image taken by `camera`: the LPS
// axis each screen direction mostly points along ("R" at the left of an anterior view).
std::array<std::string, 4> edgeLetters(const render::CameraFrame& camera);

// The scale bar's length: a round number of mm (1, 2, 5 x 10^n) near a fifth of the image width,
// for `mmPerPixel` at the chosen depth.
double scaleBarMm(double mmPerPixel, int imageWidth);

// Draws onto `image` (RGBA, top row first) taken by `camera` with `view` of `volume` (its study
// gives the patient ID); the scale bar holds at the hotspot's depth, or at the volume's centre.
void burnAnnotations(render::RgbaImage& image, const render::CameraFrame& camera,
                     const render::ViewSettings& view, const Volume& volume,
                     const AnnotationOptions& options);

}  // namespace cv::app
