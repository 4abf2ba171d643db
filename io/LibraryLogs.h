// GDCM, DCMTK and ITK print their own warnings to the console; ClearView reports problems itself,
// naming the file and the problem (and never printing patient data). Every io/ entry point that
// reaches those libraries calls one of these first.
#pragma once

namespace clearview::io {

void quietDcmtk();      // DCMTK's logger: fatal messages only
void quietLibraries();  // DCMTK, GDCM and ITK (io/VolumeReaders.cpp, which links all three)

}  // namespace clearview::io
