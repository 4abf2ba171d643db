// The archive options of clearview-render (docs/CLI.md, Archives) on top of a run:
// --find prints the archive's studies and ends the run, --study retrieves into the local study
// store and opens the study from there as --dicom would, --send stores the Secondary Capture and
// the DICOM Segmentation;
// --store-check and --store-rebuild report on the study store (docs/CLI.md, "The study store").
#pragma once

#include "app/cli/CliOptions.h"

namespace clearview::app {

// Before the study is loaded. Returns true when the run is over (--find, --store-check or
// --store-rebuild printed its JSON, or --study only retrieved, nothing else being asked); with
// --study points o.study at the store. Throws InputError (exit 3) when --store-check finds a
// problem, after its report.
bool runArchiveCommands(CliOptions& o);

// After every output is in place: with --send, the --dicom-sc and --export-seg files to the
// archive ("sent UID" on stderr, each). Throws InputError (exit 3) when the archive refuses one.
void sendArchiveCapture(const CliOptions& o);

}  // namespace clearview::app
