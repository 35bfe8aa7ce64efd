#include "expected_topology.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

namespace dmom {
namespace {

/// A polygon in library ids with its corner positions.
struct Polygon {
    std::vector<std::uint32_t> ids;
    std::vector<Mesh::Point> points;
};

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

/// Smallest-first key of an undirected edge.
EdgeKey edge_key(std::uint32_t a, std::uint32_t b) { return {std::min(a, b), std::max(a, b)}; }

/// Number of distinct ids in a polygon.
std::size_t distinct_count(std::vector<std::uint32_t> ids) {
    std::sort(ids.begin(), ids.end());
    return static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
}

/// OpenMesh's faces (corners in OpenMesh's order), mapped to library ids.
std::vector<Polygon> openmesh_polygons(const LoadedMesh& loaded,
                                       const std::vector<std::uint32_t>& id_of) {
    std::vector<Polygon> polygons;
    polygons.reserve(loaded.mesh.n_faces());
    for (auto fh : loaded.mesh.faces()) {
        Polygon p;
        for (auto vh : loaded.mesh.fv_range(fh)) {
            p.ids.push_back(id_of[static_cast<std::size_t>(vh.idx())]);
            p.points.push_back(loaded.mesh.point(vh));
        }
        polygons.push_back(std::move(p));
    }
    return polygons;
}

/// The file faces OpenMesh dropped, as the library receives them.
std::vector<Polygon> dropped_polygons(const LoadedMesh& loaded,
                                      const std::vector<std::uint32_t>& to_library) {
    std::vector<Polygon> polygons;
    for (const auto& face : loaded.faces) {
        if (face.fate != FaceFate::dropped || face.corners.empty()) continue;
        Polygon p;
        for (auto c : face.corners) {
            p.ids.push_back(to_library[c]);
            p.points.push_back(loaded.mesh.point(OpenMesh::VertexHandle(
                static_cast<int>(loaded.om_vertex[c]))));
        }
        polygons.push_back(std::move(p));
    }
    return polygons;
}

/// Union-find over polygon corners (fans of faces around a vertex).
class CornerSets {
public:
    /// `n` corners, each in its own set.
    explicit CornerSets(std::size_t n) : parent_(n) {
        std::iota(parent_.begin(), parent_.end(), std::size_t{0});
    }
    /// The representative of corner `c`'s set (with path halving).
    std::size_t find(std::size_t c) {
        while (parent_[c] != c) c = parent_[c] = parent_[parent_[c]];
        return c;
    }
    /// Merges the sets of corners `a` and `b`.
    void join(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

private:
    std::vector<std::size_t> parent_;
};

/// One polygon's use of an edge: the corners at the edge's smaller and larger id.
struct EdgeUse {
    std::size_t low_corner;
    std::size_t high_corner;
};

/// Edges of the connected polygons, each with the corners of every polygon using it once.
std::map<EdgeKey, std::vector<EdgeUse>> edge_uses(const std::vector<Polygon>& polygons,
                                                  const std::vector<std::size_t>& first_corner) {
    std::map<EdgeKey, std::vector<EdgeUse>> uses;
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        const auto& ids = polygons[f].ids;
        if (distinct_count(ids) < 3) continue;
        std::map<EdgeKey, EdgeUse> own;
        for (std::size_t k = 0; k < ids.size(); ++k) {
            const std::size_t next = (k + 1) % ids.size();
            if (ids[k] == ids[next]) continue;
            const std::size_t ck = first_corner[f] + k, cn = first_corner[f] + next;
            own.emplace(edge_key(ids[k], ids[next]),
                        ids[k] < ids[next] ? EdgeUse{ck, cn} : EdgeUse{cn, ck});
        }
        for (const auto& [key, use] : own) uses[key].push_back(use);
    }
    return uses;
}

/// Library id of every OpenMesh vertex.
std::vector<std::uint32_t> library_ids(const LoadedMesh& loaded,
                                       const std::vector<std::uint32_t>& to_library) {
    std::vector<std::uint32_t> id_of(loaded.mesh.n_vertices());
    for (std::size_t v = 0; v < id_of.size(); ++v) id_of[v] = to_library[loaded.file_vertex[v]];
    return id_of;
}

/// Neighbour sets through OpenMesh's outgoing half-edges of faces that keep their edges,
/// plus the edges of dropped faces the library keeps.
std::vector<std::vector<std::uint32_t>> neighbor_sets(
    const LoadedMesh& loaded, const std::vector<std::uint32_t>& id_of,
    const std::vector<bool>& face_connected, const std::vector<Polygon>& dropped,
    const std::map<EdgeKey, std::vector<EdgeUse>>& edges, std::size_t vertex_count) {
    std::vector<std::vector<std::uint32_t>> sets(vertex_count);
    const Mesh& mesh = loaded.mesh;
    auto connected = [&](OpenMesh::FaceHandle fh) {
        return fh.is_valid() && face_connected[static_cast<std::size_t>(fh.idx())];
    };
    for (auto vh : mesh.vertices()) {
        const auto a = id_of[static_cast<std::size_t>(vh.idx())];
        for (auto heh : mesh.voh_range(vh)) {
            const auto b = id_of[static_cast<std::size_t>(mesh.to_vertex_handle(heh).idx())];
            if (a != b && (connected(mesh.face_handle(heh)) ||
                           connected(mesh.face_handle(mesh.opposite_halfedge_handle(heh)))))
                sets[a].push_back(b);
        }
    }
    for (const auto& p : dropped) {
        for (std::size_t k = 0; k < p.ids.size(); ++k) {
            const auto a = p.ids[k], b = p.ids[(k + 1) % p.ids.size()];
            if (a == b || edges.count(edge_key(a, b)) == 0) continue;
            sets[a].push_back(b);
            sets[b].push_back(a);
        }
    }
    for (auto& s : sets) {
        std::sort(s.begin(), s.end());
        s.erase(std::unique(s.begin(), s.end()), s.end());
    }
    return sets;
}

/// Vertices on a non-manifold edge, or whose corners fall into more than one fan (corners
/// of different faces are joined through the edges they share).
std::size_t nonmanifold_vertices(const std::vector<Polygon>& polygons,
                                 const std::vector<std::size_t>& first_corner,
                                 const std::map<EdgeKey, std::vector<EdgeUse>>& edges,
                                 std::size_t vertex_count) {
    std::vector<bool> flagged(vertex_count, false);
    CornerSets fans(first_corner.back());
    for (const auto& [key, uses] : edges) {
        if (uses.size() >= 3) flagged[key.first] = flagged[key.second] = true;
        for (std::size_t u = 1; u < uses.size(); ++u) {
            fans.join(uses[0].low_corner, uses[u].low_corner);
            fans.join(uses[0].high_corner, uses[u].high_corner);
        }
    }
    constexpr std::size_t kNone = SIZE_MAX;
    std::vector<std::size_t> fan_of(vertex_count, kNone);
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        if (distinct_count(polygons[f].ids) < 3) continue;
        for (std::size_t k = 0; k < polygons[f].ids.size(); ++k) {
            const auto v = polygons[f].ids[k];
            const auto root = fans.find(first_corner[f] + k);
            if (fan_of[v] == kNone) fan_of[v] = root;
            else if (fan_of[v] != root) flagged[v] = true;
        }
    }
    return static_cast<std::size_t>(std::count(flagged.begin(), flagged.end(), true));
}

}  // namespace

bool polygon_area_is_zero(const std::vector<Mesh::Point>& corners) {
    const auto& o = corners.front();
    double n[3] = {0, 0, 0};
    double extent = 0;
    for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
        double a[3], b[3];
        for (int i = 0; i < 3; ++i) {
            a[i] = double(corners[k][i]) - double(o[i]);
            b[i] = double(corners[k + 1][i]) - double(o[i]);
        }
        n[0] += a[1] * b[2] - a[2] * b[1];
        n[1] += a[2] * b[0] - a[0] * b[2];
        n[2] += a[0] * b[1] - a[1] * b[0];
        extent = std::max({extent, a[0] * a[0] + a[1] * a[1] + a[2] * a[2],
                           b[0] * b[0] + b[1] * b[1] + b[2] * b[2]});
    }
    return std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) <= 1e-12 * extent;
}

ExpectedTopology expected_topology(const LoadedMesh& loaded,
                                   const std::vector<std::uint32_t>& to_library,
                                   std::size_t library_vertex_count) {
    const auto id_of = library_ids(loaded, to_library);
    std::vector<Polygon> polygons = openmesh_polygons(loaded, id_of);
    const std::size_t openmesh_face_count = polygons.size();
    const std::vector<Polygon> dropped = dropped_polygons(loaded, to_library);
    polygons.insert(polygons.end(), dropped.begin(), dropped.end());

    std::vector<std::size_t> first_corner{0};
    std::vector<bool> face_connected;
    ExpectedTopology t;
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        first_corner.push_back(first_corner.back() + polygons[f].ids.size());
        const bool connected = distinct_count(polygons[f].ids) >= 3;
        face_connected.push_back(connected);
        if (!connected && f < openmesh_face_count) ++t.collapsed_face_count;
        if (!connected || polygon_area_is_zero(polygons[f].points)) ++t.degenerate_face_count;
    }
    const auto edges = edge_uses(polygons, first_corner);
    t.vertex_count = library_vertex_count;
    t.face_count = polygons.size();
    t.edge_count = edges.size();
    for (const auto& [key, uses] : edges) {
        if (uses.size() == 1) ++t.boundary_edge_count;
        if (uses.size() >= 3) ++t.nonmanifold_edge_count;
    }
    t.nonmanifold_vertex_count =
        nonmanifold_vertices(polygons, first_corner, edges, library_vertex_count);
    t.neighbors = neighbor_sets(loaded, id_of, face_connected, dropped, edges, library_vertex_count);
    t.isolated_vertex_count = static_cast<std::size_t>(std::count_if(
        t.neighbors.begin(), t.neighbors.end(), [](const auto& s) { return s.empty(); }));
    return t;
}

}  // namespace dmom
