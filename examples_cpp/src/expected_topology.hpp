// OpenMesh's view of a mesh, carried over to the library's vertex ids.
//
// OpenMesh and the library number the same surface differently: OpenMesh adds copies of the
// vertices of faces it splits off complex edges, and keeps apart coincident vertices the
// library welds. Mapping every OpenMesh vertex to the file vertex it copies, then through
// the library's weld map, expresses OpenMesh's faces, edges and neighbour sets in the
// library's ids so the two can be compared count by count and vertex by vertex.
#pragma once

#include "mesh_loader.hpp"

#include <cstdint>
#include <vector>

namespace dmom {

/// Counts and neighbour sets derived from OpenMesh's mesh in library vertex ids.
struct ExpectedTopology {
    std::size_t vertex_count = 0;
    std::size_t face_count = 0;
    std::size_t edge_count = 0;
    std::size_t boundary_edge_count = 0;
    std::size_t nonmanifold_edge_count = 0;
    std::size_t nonmanifold_vertex_count = 0;
    std::size_t isolated_vertex_count = 0;
    std::size_t degenerate_face_count = 0;
    std::size_t collapsed_face_count = 0;  ///< faces left with < 3 distinct ids by welding
    std::vector<std::vector<std::uint32_t>> neighbors;  ///< sorted, per library vertex
};

/// OpenMesh's topology of `loaded` in library ids. `to_library[f]` is the library id of file
/// vertex `f`, `library_vertex_count` the number of library ids.
///
/// Faces OpenMesh dropped (repeated indices) are given to the library as they are in the
/// file, so they are added here under the library's documented rule: a face with fewer than
/// 3 distinct vertices is degenerate and has no edges; one with 3 or more keeps the edges
/// between consecutive distinct corners. A face counts once per edge it uses.
ExpectedTopology expected_topology(const LoadedMesh& loaded,
                                   const std::vector<std::uint32_t>& to_library,
                                   std::size_t library_vertex_count);

/// Whether a polygon has zero area under the library's rule: the Newell normal's length is at
/// most 1e-12 times the squared largest distance of a corner from the first corner.
bool polygon_area_is_zero(const std::vector<Mesh::Point>& corners);

}  // namespace dmom
