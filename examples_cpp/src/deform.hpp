// `deltamush_openmesh deform MESH OUT`: a worked example of the whole C API.
#pragma once

#include <iosfwd>
#include <string>

namespace dmom {

/// Loads MESH with OpenMesh, rigs it with two bones split along the longest bounding-box axis
/// (rigid weights from dm_skeleton_rigid_weights), binds, bends the second bone by 90 degrees
/// about the middle axis, evaluates Delta Mush with collision resolution on, writes the result
/// to OUT with OpenMesh and prints the collision report and the intersecting face pairs of the
/// rest mesh, of plain rigid skinning and of the result. Returns kExitMismatch when the mush
/// had no contact but the result has a pair the rest mesh does not (the library's guarantee).
int run_deform(const std::string& mesh_path, const std::string& out_path, std::ostream& out);

}  // namespace dmom
