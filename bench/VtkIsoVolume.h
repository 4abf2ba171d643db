// The VTK peers' volume (bench/vtk_peer.cpp, bench/vtk_first_image.cpp): vtkGPUVolumeRayCastMapper
// in isosurface blend mode with ClearView's skin (-500 HU) and, for two, bone (300 HU) iso-values,
// shaded, trilinear, the sample distance half the smallest voxel spacing, so that VTK casts the
// rays ClearView casts. Non-Qt VTK modules only.
#pragma once

#include <vtkColorTransferFunction.h>
#include <vtkContourValues.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkPiecewiseFunction.h>
#include <vtkSmartPointer.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <algorithm>

namespace clearview::bench {

// `mapper` has its input set; `spacing` is the input's voxel spacing (mm).
inline vtkSmartPointer<vtkVolume> isoVolume(vtkGPUVolumeRayCastMapper* mapper,
                                            const double spacing[3], int isos) {
    mapper->SetBlendModeToIsoSurface();
    mapper->SetAutoAdjustSampleDistances(false);
    mapper->SetSampleDistance(float(0.5 * std::min({spacing[0], spacing[1], spacing[2]})));
    auto color = vtkSmartPointer<vtkColorTransferFunction>::New();
    color->AddRGBPoint(-500, 0.9, 0.7, 0.6);
    color->AddRGBPoint(300, 1.0, 1.0, 0.9);
    auto opacity = vtkSmartPointer<vtkPiecewiseFunction>::New();
    opacity->AddPoint(-1024, isos == 2 ? 0.3 : 1.0);
    opacity->AddPoint(3071, 1.0);
    auto property = vtkSmartPointer<vtkVolumeProperty>::New();
    property->SetColor(color);
    property->SetScalarOpacity(opacity);
    property->ShadeOn();
    property->SetInterpolationTypeToLinear();
    property->GetIsoSurfaceValues()->SetValue(0, -500);
    if (isos == 2)
        property->GetIsoSurfaceValues()->SetValue(1, 300);
    auto volume = vtkSmartPointer<vtkVolume>::New();
    volume->SetMapper(mapper);
    volume->SetProperty(property);
    return volume;
}

}  // namespace clearview::bench
