// Where outputs may go, for the window and the CLI alike: never over any file the run reads (the
// volume and the data files its header names, every slice of a DICOM series, labels, label names,
// transfer functions, meshes, the session), never into a DICOM series' folder tree, never onto
// a device, pipe or folder, never over an existing file unless the user said so. A single volume
// file's folder is not protected: only the file itself (and its data files).
//
// The writing itself goes through clearview::OutputFiles (core/AtomicFile.h): staged (an unnamed
// file where the file system has them, so that kill -9 leaves nothing), then made visible all
// together; a failure names the file and gives the system's reason.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "app/common/Study.h"
#include "core/AtomicFile.h"
#include "render/ViewSettings.h"

namespace clearview::app {

// Everything a run reads. `request` is what was asked (a sample is resolved to its files here),
// `study` what was loaded (null before or without one: then the series' files are not known),
// `view` gives the layers' meshes and transfer-function files, `more` anything else (the session).
ProtectedPaths runInputs(const StudyRequest& request, const Study* study,
                         const render::ViewSettings& view,
                         const std::vector<ProtectedPath>& more = {});

// The data files a detached volume header names (MetaImage ElementDataFile, NRRD "data file"),
// as paths; empty for a file that holds its own data or is no such header. Reads at most the
// header's first 64 KiB and only from a regular file.
std::vector<std::string> volumeDataFiles(const std::string& headerPath);

// The checks of an output made before long work (the file dialog, the CLI before rendering).
// Throws clearview::OutputError naming the file and the reason.
void checkOutputPath(const std::string& path, const ProtectedPaths& inputs, bool overwrite);

// One output written under these rules: `write` gets a temporary path and writes the whole file
// there; it becomes `path` only when it succeeded. Throws what `write` throws, or OutputError.
void writeOutput(const std::string& path, const ProtectedPaths& inputs, bool overwrite,
                 const std::function<void(const std::string& temporary)>& write);

}  // namespace clearview::app
