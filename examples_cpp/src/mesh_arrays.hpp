// The file's vertices and faces, recovered from a LoadedMesh, in the C API's layout.
#pragma once

#include "deltamush.hpp"
#include "mesh_loader.hpp"

namespace dmom {

/// Positions of the file's vertices (OpenMesh's copies left out) and every face the file's
/// reader produced, including those OpenMesh dropped.
MeshArrays mesh_arrays(const LoadedMesh& loaded);

/// Length of the diagonal of the positions' bounding box.
double bbox_diagonal(const MeshArrays& mesh);

}  // namespace dmom
