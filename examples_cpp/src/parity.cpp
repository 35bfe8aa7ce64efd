#include "parity.hpp"

#include "deltamush.hpp"
#include "expected_topology.hpp"
#include "mesh_arrays.hpp"
#include "mesh_loader.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <utility>
#include <vector>

namespace dmom {
namespace {

/// Counts the comparisons of one pass.
struct Tally {
    std::size_t mismatches = 0;
};

/// Prints one compared row (OpenMesh's expected value, the library's, whether they agree) and
/// counts a mismatch; the library's column is 8 wide, followed by a space when it is full.
void print_row(std::ostream& out, Tally& tally, const char* what, const std::string& expected,
               const std::string& library, bool ok) {
    if (!ok) ++tally.mismatches;
    out << "  " << std::left << std::setw(24) << what << "openmesh " << std::setw(34) << expected
        << "library " << std::setw(8) << library << (library.size() < 8 ? "" : " ")
        << (ok ? "ok" : "MISMATCH") << '\n';
}

/// Prints one compared quantity; `how` says how the expected value follows from OpenMesh.
void compare(std::ostream& out, Tally& tally, const char* what, std::size_t expected,
             std::size_t library, const std::string& how = "") {
    std::ostringstream left;
    left << expected;
    if (!how.empty()) left << " (" << how << ")";
    print_row(out, tally, what, left.str(), std::to_string(library), expected == library);
}

/// Compares every library vertex's neighbour set; prints the first few differences.
void compare_neighbors(std::ostream& out, Tally& tally, const dm_deformer* d,
                       const ExpectedTopology& expected) {
    std::vector<std::uint32_t> got;
    std::size_t differ = 0;
    for (std::uint32_t v = 0; v < expected.neighbors.size(); ++v) {
        vertex_neighbors(d, v, got);
        if (got == expected.neighbors[v]) continue;
        if (++differ <= 5) {
            out << "    vertex " << v << ": openmesh {";
            for (auto n : expected.neighbors[v]) out << ' ' << n;
            out << " } library {";
            for (auto n : got) out << ' ' << n;
            out << " }\n";
        }
    }
    if (differ) ++tally.mismatches;
    const std::size_t n = expected.neighbors.size();
    out << "  " << std::left << std::setw(24) << "neighbour sets" << (n - differ) << " of " << n
        << " vertices equal  " << (differ ? "MISMATCH" : "ok") << '\n';
}

/// Number of distinct values in a weld map.
std::size_t distinct_ids(std::vector<std::uint32_t> map) {
    std::sort(map.begin(), map.end());
    return static_cast<std::size_t>(std::unique(map.begin(), map.end()) - map.begin());
}

/// Input vertices farther than the tolerance from the first input vertex of their welded
/// vertex (a weld the library should not have made). Zero tolerance welds exact copies only.
std::size_t welds_beyond_tolerance(const MeshArrays& arrays, const std::vector<std::uint32_t>& map,
                                   float tolerance) {
    const double radius = double(tolerance) * bbox_diagonal(arrays);
    std::vector<std::uint32_t> first(map.size(), UINT32_MAX);
    std::size_t bad = 0;
    for (std::uint32_t i = 0; i < map.size(); ++i) {
        if (map[i] >= map.size()) return map.size();
        if (first[map[i]] == UINT32_MAX) first[map[i]] = i;
        double d2 = 0;
        for (int k = 0; k < 3; ++k) {
            const double diff = double(arrays.positions[3 * i + k]) -
                                double(arrays.positions[3 * first[map[i]] + k]);
            d2 += diff * diff;
        }
        if (std::sqrt(d2) > radius * (1 + 1e-5)) ++bad;
    }
    return bad;
}

/// OpenMesh's own counts of the mesh as loaded (no mapping).
struct NativeCounts {
    std::size_t edges = 0, boundary_edges = 0, nonmanifold_vertices = 0, isolated_vertices = 0;
    std::size_t flagged_vertices = 0, flagged_edges = 0, flagged_faces = 0;  // fixed_nonmanifold
};

/// Counts OpenMesh's boundary, non-manifold, isolated and flagged elements.
NativeCounts native_counts(const Mesh& m) {
    NativeCounts n;
    n.edges = m.n_edges();
    for (auto eh : m.edges()) {
        n.boundary_edges += m.is_boundary(eh);
        n.flagged_edges += m.status(eh).fixed_nonmanifold();
    }
    for (auto vh : m.vertices()) {
        n.nonmanifold_vertices += !m.is_manifold(vh);
        n.isolated_vertices += m.is_isolated(vh);
        n.flagged_vertices += m.status(vh).fixed_nonmanifold();
    }
    for (auto fh : m.faces()) n.flagged_faces += m.status(fh).fixed_nonmanifold();
    return n;
}

/// Checks the weld map: the identity with welding off; otherwise every weld within tolerance.
/// Returns the number of file vertices welded into others.
std::size_t check_weld_map(std::ostream& out, Tally& tally, const MeshArrays& arrays,
                           const std::vector<std::uint32_t>& map, float tolerance) {
    const std::size_t merged = map.size() - distinct_ids(map);
    if (tolerance < 0) {
        out << "[welding off]\n";
        std::size_t renumbered = 0;
        for (std::uint32_t i = 0; i < map.size(); ++i) renumbered += map[i] != i;
        compare(out, tally, "weld map = identity", 0, renumbered, "entries with map[i] != i");
        return merged;
    }
    out << "[welding " << tolerance << " of the bounding-box diagonal]\n";
    if (merged)
        out << "  note: the library welded " << merged << " file vertices into coincident"
            << " ones that OpenMesh keeps apart; OpenMesh's elements are compared through"
            << " dm_deformer_weld_map\n";
    compare(out, tally, "welds within tolerance", 0, welds_beyond_tolerance(arrays, map, tolerance),
            "vertices welded too far");
    return merged;
}

/// "N - k copies - m welded": how the expected vertex count follows from OpenMesh's.
std::string vertex_count_how(const LoadedMesh& loaded, std::size_t merged) {
    if (loaded.duplicated_vertex_count() == 0 && merged == 0) return "";
    std::ostringstream how;
    how << loaded.mesh.n_vertices();
    if (loaded.duplicated_vertex_count()) how << " - " << loaded.duplicated_vertex_count() << " copies";
    if (merged) how << " - " << merged << " welded";
    return how.str();
}

/// Whether the library sees exactly OpenMesh's mesh: no copies, no dropped faces, no welds.
bool same_as_openmesh(const LoadedMesh& loaded, const ExpectedTopology& e, std::size_t merged) {
    const std::size_t dropped = e.face_count - loaded.mesh.n_faces();
    return loaded.duplicated_vertex_count() == 0 && dropped == 0 && merged == 0;
}

/// The upper middle of `lengths` over `diagonal`, as the library defines its median edge
/// (0 without lengths or with a zero diagonal).
double median_over(std::vector<double> lengths, double diagonal) {
    if (lengths.empty() || diagonal == 0.0) return 0.0;
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    return lengths[lengths.size() / 2] / diagonal;
}

/// OpenMesh's median edge length (the upper middle one) over its bounding-box diagonal.
double openmesh_median_edge(const Mesh& m) {
    if (m.n_vertices() == 0) return 0.0;
    std::vector<double> lengths;
    for (auto eh : m.edges()) lengths.push_back(m.calc_edge_length(eh));
    Mesh::Point lo = m.point(*m.vertices_begin()), hi = lo;
    for (auto vh : m.vertices()) {
        lo.minimize(m.point(vh));
        hi.maximize(m.point(vh));
    }
    return median_over(std::move(lengths), (hi - lo).norm());
}

/// The median edge length (the upper middle one) over the bounding-box diagonal of the
/// library's vertices, from OpenMesh's edges in library ids (the neighbour sets) and each
/// library vertex at the position of the first file vertex welded into it.
double mapped_median_edge(const MeshArrays& arrays, const std::vector<std::uint32_t>& map,
                          const ExpectedTopology& e) {
    std::vector<std::size_t> first(e.neighbors.size(), map.size());
    for (std::size_t i = map.size(); i-- > 0;) first[map[i]] = i;
    auto point = [&](std::uint32_t v) { return &arrays.positions[3 * first[v]]; };
    std::vector<double> lengths;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::uint32_t v = 0; v < e.neighbors.size(); ++v) {
        const float* p = point(v);
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], double(p[k]));
            hi[k] = std::max(hi[k], double(p[k]));
        }
        for (auto n : e.neighbors[v]) {
            if (n < v) continue;
            const float* q = point(n);
            lengths.push_back(std::hypot(double(p[0]) - q[0], double(p[1]) - q[1], double(p[2]) - q[2]));
        }
    }
    return median_over(std::move(lengths), std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
}

/// Compares the median edge length over the diagonal (`dm_deformer_median_edge_length`):
/// OpenMesh's own when the library sees exactly OpenMesh's mesh, else mapped; the two agree
/// to single precision.
void compare_median_edge(std::ostream& out, Tally& tally, double expected, const std::string& how,
                         float library) {
    const bool ok = std::fabs(library - expected) <= 1e-5 * expected || library == expected;
    std::ostringstream left, right;
    left << expected << " (" << how << ")";
    right << library;
    print_row(out, tally, "median edge / diagonal", left.str(), right.str(), ok);
}

/// The expected counts: OpenMesh's own when the library sees exactly OpenMesh's mesh
/// (`same_mesh`, from `same_as_openmesh`), else OpenMesh's elements mapped to library ids.
void compare_counts(std::ostream& out, Tally& tally, const LoadedMesh& loaded,
                    const ExpectedTopology& e, const dm_topology_info& info, std::size_t merged,
                    bool same_mesh) {
    const std::size_t dropped = e.face_count - loaded.mesh.n_faces();
    const NativeCounts n = native_counts(loaded.mesh);
    const std::string src = same_mesh ? "openmesh's own" : "mapped";
    compare(out, tally, "vertices", loaded.mesh.n_vertices() - loaded.duplicated_vertex_count() - merged,
            info.vertex_count, vertex_count_how(loaded, merged));
    compare(out, tally, "input vertices", loaded.file_vertex_count(), info.input_vertex_count);
    compare(out, tally, "faces", e.face_count, info.face_count,
            dropped ? std::to_string(loaded.mesh.n_faces()) + " + " + std::to_string(dropped) +
                          " dropped"
                    : "");
    compare(out, tally, "edges", same_mesh ? n.edges : e.edge_count, info.edge_count,
            same_mesh ? src : src + "; openmesh has " + std::to_string(n.edges));
    compare(out, tally, "boundary edges", same_mesh ? n.boundary_edges : e.boundary_edge_count,
            info.boundary_edge_count, src);
    compare(out, tally, "non-manifold edges", same_mesh ? 0 : e.nonmanifold_edge_count,
            info.nonmanifold_edge_count, src);
    compare(out, tally, "non-manifold vertices",
            same_mesh ? n.nonmanifold_vertices : e.nonmanifold_vertex_count,
            info.nonmanifold_vertex_count, same_mesh ? "!is_manifold" : "mapped fans");
    compare(out, tally, "isolated vertices", same_mesh ? n.isolated_vertices : e.isolated_vertex_count,
            info.isolated_vertex_count, src);
    compare(out, tally, "degenerate faces", e.degenerate_face_count, info.degenerate_face_count,
            e.collapsed_face_count ? std::to_string(e.collapsed_face_count) + " collapsed by welding"
                                   : "zero area or < 3 distinct");
}

/// One comparison pass for a deformer built with `tolerance` (< 0: welding off).
std::size_t compare_pass(std::ostream& out, const LoadedMesh& loaded, const MeshArrays& arrays,
                         float tolerance) {
    Tally tally;
    const Deformer d = create_deformer(arrays, &tolerance);
    const dm_topology_info info = topology(d.get());
    const auto map = weld_map(d.get(), arrays.vertex_count());
    const std::size_t merged = check_weld_map(out, tally, arrays, map, tolerance);
    const ExpectedTopology e = expected_topology(loaded, map, info.vertex_count);
    const bool same_mesh = same_as_openmesh(loaded, e, merged);
    compare_counts(out, tally, loaded, e, info, merged, same_mesh);
    const double median = same_mesh ? openmesh_median_edge(loaded.mesh) : mapped_median_edge(arrays, map, e);
    compare_median_edge(out, tally, median, same_mesh ? "openmesh's own" : "mapped",
                        median_edge_length(d.get()));
    compare_neighbors(out, tally, d.get(), e);
    out << "  (library also reports " << info.triangle_count << " triangles, "
        << info.boundary_loop_count << " boundary loops)\n";
    return tally.mismatches;
}

/// OpenMesh's own figures for the mesh as loaded.
void print_openmesh_summary(std::ostream& out, const LoadedMesh& loaded) {
    const Mesh& m = loaded.mesh;
    const NativeCounts n = native_counts(m);
    out << "openmesh: " << m.n_vertices() << " vertices, " << m.n_edges() << " edges, "
        << m.n_faces() << " faces, " << n.boundary_edges << " boundary edges, "
        << n.nonmanifold_vertices << " non-manifold vertices (is_manifold), "
        << n.isolated_vertices << " isolated; fixed_nonmanifold: " << n.flagged_vertices
        << " vertices, " << n.flagged_edges << " edges, " << n.flagged_faces << " faces\n";
    out << "file:     " << loaded.file_vertex_count() << " vertices, " << loaded.faces.size()
        << " faces\n";
}

/// Explains what OpenMesh's importer changed (each is accounted for in the comparison).
void print_import_notes(std::ostream& out, const LoadedMesh& loaded) {
    if (const auto split = loaded.face_count(FaceFate::split_off))
        out << "note: OpenMesh could not add " << split << " face(s) at complex (non-manifold or"
            << " inconsistently oriented) edges or vertices and added them on "
            << loaded.duplicated_vertex_count() << " fresh vertex copies (an original used only by"
            << " such faces is left isolated in OpenMesh); the copies are mapped back to the file"
            << " vertices they copy\n";
    if (const auto dropped = loaded.face_count(FaceFate::dropped))
        out << "note: OpenMesh dropped " << dropped << " face(s) with repeated or invalid indices;"
            << " the library receives them and keeps them as faces (degenerate when they have"
            << " fewer than 3 distinct vertices)\n";
    if (loaded.skipped_face_count)
        out << "note: OpenMesh's OBJ reader removes repeated corners from a face and skipped "
            << loaded.skipped_face_count << " face line(s) left with fewer than 3; neither"
            << " OpenMesh nor the library receives them\n";
    if (loaded.off_comments_stripped)
        out << "note: the OFF file has '#' comment lines, which OpenMesh 9's OFF reader takes"
            << " for the counts after the header; read with the comment lines removed\n";
}

}  // namespace

int run_parity(const std::string& path, std::ostream& out) {
    const LoadedMesh loaded = load_mesh(path);
    const MeshArrays arrays = mesh_arrays(loaded);
    out << "parity: " << path << '\n';
    print_openmesh_summary(out, loaded);
    print_import_notes(out, loaded);
    std::size_t mismatches = compare_pass(out, loaded, arrays, -1.0f);
    mismatches += compare_pass(out, loaded, arrays, default_weld_tolerance());
    if (mismatches) {
        out << "parity: FAILED (" << mismatches << " unexplained difference(s))\n";
        return kExitMismatch;
    }
    out << "parity: OK\n";
    return kExitOk;
}

}  // namespace dmom
