#pragma once
/// \file fields.vtk of a run directory: the pressure field of fields.h5 on its (r', z) grid as a
/// VTK rectilinear grid (legacy format, binary), which ParaView opens as a structured grid:
/// x = r' (m, from the radial origin of fields.h5), y = height relative to the measured free
/// surface (m; -depth, so that up is up), one layer in z.
#include <string>

#include "rodpull/measure/field_accumulator.hpp"

namespace rodpull::io {

/// Write fields.vtk atomically: P_static_Pa, P_steady_Pa, R_jam, R_jam_static, R_jam_excess and
/// P_steady_count as point data (NaN where a window holds no grain).
void write_fields_vtk(const std::string& path, const measure::FieldAccumulator& acc, const measure::FieldSummary& s);

}  // namespace rodpull::io
