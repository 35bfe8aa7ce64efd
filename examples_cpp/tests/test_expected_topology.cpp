// Unit tests of the OpenMesh side of the parity check: meshes loaded through the recording
// importer, and the expected topology in library ids, against counts worked out by hand.
// These run without the library's topology, so a bug in the reference cannot hide behind an
// equal bug in the library.
#include "expected_topology.hpp"
#include "mesh_loader.hpp"

#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

namespace {

int failures = 0;

void expect_eq(std::size_t got, std::size_t want, const std::string& what) {
    if (got == want) return;
    ++failures;
    std::printf("FAILED %s: got %zu, want %zu\n", what.c_str(), got, want);
}

/// Writes `text` to a temporary file with extension `ext` and loads it.
dmom::LoadedMesh load_text(const std::string& name, const std::string& text) {
    const std::string path = "test_expected_topology_" + name;
    std::ofstream(path) << text;
    return dmom::load_mesh(path);
}

std::vector<std::uint32_t> identity(std::size_t n) {
    std::vector<std::uint32_t> ids(n);
    std::iota(ids.begin(), ids.end(), 0u);
    return ids;
}

/// Three triangles on edge 0-1: OpenMesh copies the third one's vertices; mapped back, the
/// file's 5 vertices have 7 edges, one of them non-manifold, and 6 boundary edges.
void fin() {
    const auto m = load_text("fin.obj",
                             "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\n"
                             "f 1 2 3\nf 2 1 4\nf 1 2 5\n");
    expect_eq(m.mesh.n_vertices(), 8, "fin: openmesh vertices");
    expect_eq(m.duplicated_vertex_count(), 3, "fin: copies");
    expect_eq(m.face_count(dmom::FaceFate::split_off), 1, "fin: split-off faces");
    const auto t = dmom::expected_topology(m, identity(5), 5);
    expect_eq(t.edge_count, 7, "fin: edges");
    expect_eq(t.boundary_edge_count, 6, "fin: boundary edges");
    expect_eq(t.nonmanifold_edge_count, 1, "fin: non-manifold edges");
    expect_eq(t.nonmanifold_vertex_count, 2, "fin: non-manifold vertices");
    expect_eq(t.neighbors[0].size(), 4, "fin: neighbours of vertex 0");
    expect_eq(t.neighbors[4].size(), 2, "fin: neighbours of vertex 4");
    expect_eq(t.isolated_vertex_count, 0, "fin: isolated");
}

/// Two triangles sharing only vertex 0: one non-manifold vertex, no non-manifold edge.
void bowtie() {
    const auto m = load_text("bowtie.off", "OFF\n5 2 0\n0 0 0\n1 1 0\n1 -1 0\n-1 1 0\n-1 -1 0\n"
                                           "3 0 2 1\n3 0 3 4\n");
    const auto t = dmom::expected_topology(m, identity(5), 5);
    expect_eq(t.edge_count, 6, "bowtie: edges");
    expect_eq(t.nonmanifold_edge_count, 0, "bowtie: non-manifold edges");
    expect_eq(t.nonmanifold_vertex_count, 1, "bowtie: non-manifold vertices");
}

/// Two quads with separate copies of the shared column; welding 4->1 and 6->3 (ids 0..5)
/// joins them into a 2x1 strip: 7 edges, 6 on the boundary, vertex 1 has 3 neighbours.
void welded_seam() {
    const auto m = load_text("seam.obj",
                             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 1 0 0\nv 2 0 0\nv 1 1 0\n"
                             "v 2 1 0\nf 1 2 4 3\nf 5 6 8 7\n");
    const std::vector<std::uint32_t> weld{0, 1, 2, 3, 1, 4, 3, 5};
    const auto t = dmom::expected_topology(m, weld, 6);
    expect_eq(t.edge_count, 7, "seam: edges");
    expect_eq(t.boundary_edge_count, 6, "seam: boundary edges");
    expect_eq(t.neighbors[1].size(), 3, "seam: neighbours of the welded vertex");
    expect_eq(t.nonmanifold_vertex_count, 0, "seam: non-manifold vertices");
}

/// OpenMesh drops faces with repeated indices; the library keeps them: (0,1,1) has no edges,
/// (2,3,1,3) has 3 distinct corners and keeps edges 2-3 and 1-3; (0,4,5) is flat.
void dropped_and_flat() {
    const auto m = load_text("dropped.off", "OFF\n6 4 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 0 0\n"
                                            "3 0 0\n3 0 1 2\n3 0 1 1\n4 2 3 1 3\n3 0 4 5\n");
    expect_eq(m.face_count(dmom::FaceFate::dropped), 2, "dropped: dropped faces");
    const auto t = dmom::expected_topology(m, identity(6), 6);
    expect_eq(t.face_count, 4, "dropped: faces");
    expect_eq(t.edge_count, 3 + 2 + 3, "dropped: edges");
    expect_eq(t.degenerate_face_count, 3, "dropped: degenerate faces");
    expect_eq(t.neighbors[3].size(), 2, "dropped: neighbours of vertex 3");
}

}  // namespace

int main() {
    fin();
    bowtie();
    welded_seam();
    dropped_and_flat();
    std::printf("%s\n", failures ? "test_expected_topology: FAILED" : "test_expected_topology: ok");
    return failures ? 1 : 0;
}
