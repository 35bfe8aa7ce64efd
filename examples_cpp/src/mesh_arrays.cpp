#include "mesh_arrays.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dmom {

MeshArrays mesh_arrays(const LoadedMesh& loaded) {
    MeshArrays arrays;
    arrays.positions.reserve(3 * loaded.file_vertex_count());
    for (auto v : loaded.om_vertex) {
        const auto& p = loaded.mesh.point(OpenMesh::VertexHandle(static_cast<int>(v)));
        arrays.positions.insert(arrays.positions.end(), {p[0], p[1], p[2]});
    }
    for (const auto& face : loaded.faces) {
        if (face.corners.empty()) continue;
        arrays.face_sizes.push_back(static_cast<std::uint32_t>(face.corners.size()));
        arrays.face_indices.insert(arrays.face_indices.end(), face.corners.begin(),
                                   face.corners.end());
    }
    return arrays;
}

double bbox_diagonal(const MeshArrays& mesh) {
    double lo[3], hi[3];
    std::fill(lo, lo + 3, std::numeric_limits<double>::infinity());
    std::fill(hi, hi + 3, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], double(mesh.positions[i]));
        hi[i % 3] = std::max(hi[i % 3], double(mesh.positions[i]));
    }
    if (mesh.positions.empty()) return 0;
    return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                     (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

}  // namespace dmom
