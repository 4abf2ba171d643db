// Triangle meshes from STL, OBJ or PLY files (VTK's readers, non-Qt modules only), taken to be in
// LPS mm. Throws cv::InputError naming the file.
#pragma once

#include <string>

#include "io/data/Mesh.h"

namespace cv::io {

Mesh readMesh(const std::string& path);

}  // namespace cv::io
