// Series Numbers for the Secondary Captures ClearView files into a study: each export is a series
// of its own (one image), numbered 9001, 9002, ... within the study, so that a PACS lists them
// apart and in the order they were made. The numbers given are kept per study in
// $XDG_STATE_HOME/clearview/capture-series.json (else ~/.local/state/clearview/...), read and
// written under a lock, so concurrent exports (a batch's jobs) never share one.
#pragma once

#include <string>

namespace clearview::app {

inline constexpr int kFirstCaptureSeries = 9001;

// The next Series Number for a capture in study `studyUid`, recorded as given. Where the state
// cannot be kept (no writable state folder, a damaged file), a number from the time of day
// (9001 + the second of the day / 10) is given instead: still apart from earlier exports of that
// day, and never a reason to fail an export.
int nextCaptureSeriesNumber(const std::string& studyUid);

// The state file's path.
std::string captureSeriesFile();

}  // namespace clearview::app
