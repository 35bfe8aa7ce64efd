// Loading meshes with OpenMesh while recording the file's own vertices and faces.
//
// OpenMesh's importer changes what it reads: faces with repeated indices are dropped, and a
// face that would make an edge or vertex complex (non-manifold, or inconsistently oriented)
// gets fresh copies of its vertices. To give the deformer "the same vertices and faces" as
// the file, the loader wraps OpenMesh's importer and writes down every face the reader hands
// over, what OpenMesh did with it, and which file vertex each OpenMesh vertex copies.
#pragma once

// MeshIO must come before the mesh kernel (OpenMesh requirement).
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <cstdint>
#include <string>
#include <vector>

namespace dmom {

/// The OpenMesh mesh type used throughout: polygons, float points.
using Mesh = OpenMesh::PolyMesh_ArrayKernelT<>;

/// What OpenMesh's importer did with one face of the file.
enum class FaceFate {
    kept,         ///< added as read
    split_off,    ///< refused (complex edge/vertex); added on fresh copies of its vertices
    dropped,      ///< refused for good: repeated or invalid indices, or fewer than 3 corners
};

/// One face as the file's reader handed it to the importer.
struct FileFace {
    std::vector<std::uint32_t> corners;  ///< file vertex ids
    FaceFate fate = FaceFate::kept;
};

/// A mesh read by OpenMesh, together with the file's vertices and faces.
struct LoadedMesh {
    Mesh mesh;                                ///< OpenMesh's mesh (statuses requested)
    std::vector<std::uint32_t> file_vertex;   ///< OpenMesh vertex -> file vertex it copies
    std::vector<std::uint32_t> om_vertex;     ///< file vertex -> its OpenMesh vertex
    std::vector<FileFace> faces;              ///< every face the reader produced, in order
    bool off_comments_stripped = false;       ///< OFF read without its comment lines
    std::size_t skipped_face_count = 0;       ///< OBJ face lines the reader never passed on

    /// Number of vertices in the file (OpenMesh's own copies excluded).
    std::size_t file_vertex_count() const { return om_vertex.size(); }
    /// Number of vertices OpenMesh added as copies for split-off faces.
    std::size_t duplicated_vertex_count() const {
        return mesh.n_vertices() - om_vertex.size();
    }
    /// Number of file faces with the given fate.
    std::size_t face_count(FaceFate fate) const;
};

/// Reads an OBJ/OFF/PLY/STL file (anything OpenMesh reads). Throws std::runtime_error with a
/// message naming the file when it cannot be read or holds no vertices or no faces.
LoadedMesh load_mesh(const std::string& path);

/// Writes `mesh` (format chosen by the extension). Throws std::runtime_error on failure.
void write_mesh(const Mesh& mesh, const std::string& path);

}  // namespace dmom
