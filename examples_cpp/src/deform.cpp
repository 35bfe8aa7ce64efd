#include "deform.hpp"

#include "deltamush.hpp"
#include "mesh_arrays.hpp"
#include "mesh_loader.hpp"
#include "parity.hpp"

#include <algorithm>
#include <array>
#include <iterator>
#include <utility>
#include <cmath>
#include <limits>
#include <numeric>
#include <ostream>
#include <vector>

namespace dmom {
namespace {

using Matrix = std::array<float, 16>;  // column-major 4x4
constexpr float kQuarterTurn = 1.57079632679489662f;  // 90 degrees

/// Axis-aligned bounds of the positions and their axes sorted by extent (longest first).
struct Bounds {
    std::array<float, 3> lo{}, hi{};
    std::array<int, 3> axes_by_extent{};

    /// Centre along axis `a`.
    float centre(int a) const { return 0.5f * (lo[a] + hi[a]); }
};

/// The bounds of the rest positions.
Bounds bounds_of(const MeshArrays& mesh) {
    Bounds b;
    b.lo.fill(std::numeric_limits<float>::infinity());
    b.hi.fill(-std::numeric_limits<float>::infinity());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        b.lo[i % 3] = std::min(b.lo[i % 3], mesh.positions[i]);
        b.hi[i % 3] = std::max(b.hi[i % 3], mesh.positions[i]);
    }
    std::iota(b.axes_by_extent.begin(), b.axes_by_extent.end(), 0);
    std::stable_sort(b.axes_by_extent.begin(), b.axes_by_extent.end(),
                     [&](int x, int y) { return b.hi[x] - b.lo[x] > b.hi[y] - b.lo[y]; });
    return b;
}

/// A chain of three joints along the longest axis: start, middle (the bend), end.
std::array<float, 9> joint_positions(const Bounds& b) {
    const int axis = b.axes_by_extent[0];
    std::array<float, 9> joints{};
    for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) joints[3 * j + k] = b.centre(k);
    joints[0 + axis] = b.lo[axis];
    joints[6 + axis] = b.hi[axis];
    return joints;
}

/// Rotation by `angle` about coordinate axis `axis` through `pivot`, column-major.
Matrix rotation_about(int axis, float angle, const float* pivot) {
    Matrix m{};
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const float c = std::cos(angle), s = std::sin(angle);
    m[4 * axis + axis] = 1;
    m[4 * u + u] = c;
    m[4 * u + v] = s;
    m[4 * v + u] = -s;
    m[4 * v + v] = c;
    m[15] = 1;
    for (int r = 0; r < 3; ++r) {  // translation = pivot - R * pivot
        float rp = 0;
        for (int k = 0; k < 3; ++k) rp += m[4 * k + r] * pivot[k];
        m[12 + r] = pivot[r] - rp;
    }
    return m;
}

/// Joint world matrices of the pose: the root stays, the middle joint (and the end joint it
/// carries) turns by 90 degrees about the middle bounding-box axis.
std::vector<float> bent_pose(const Bounds& b, const std::array<float, 9>& joints) {
    const Matrix identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const Matrix bend = rotation_about(b.axes_by_extent[1], kQuarterTurn, &joints[3]);
    std::vector<float> pose;
    for (const Matrix* m : {&identity, &bend, &bend}) pose.insert(pose.end(), m->begin(), m->end());
    return pose;
}

/// Binds a rigid two-bone skin: each vertex follows the bone nearest to it.
void set_rigid_skin(dm_deformer* d, const MeshArrays& mesh, const std::array<float, 9>& joints,
                    std::vector<std::uint32_t>& bone_of) {
    const std::int32_t parents[3] = {-1, 0, 1};
    bone_of.assign(mesh.vertex_count(), 0);
    check(dm_skeleton_rigid_weights(joints.data(), parents, 3, mesh.positions.data(), 0,
                                    mesh.vertex_count(), bone_of.data()),
          "dm_skeleton_rigid_weights");
    const std::vector<float> weights(mesh.vertex_count(), 1.0f);
    dm_skin_desc skin;
    dm_skin_desc_default(&skin);
    skin.bone_count = 3;
    skin.influences_per_vertex = 1;
    skin.bone_indices = bone_of.data();
    skin.bone_weights = weights.data();
    check(dm_deformer_set_skin(d, &skin), "dm_deformer_set_skin");
}

/// Positions of plain rigid skinning (each vertex moved by its bone's matrix).
std::vector<float> rigid_skinning(const MeshArrays& mesh, const std::vector<std::uint32_t>& bone_of,
                                  const std::vector<float>& pose) {
    std::vector<float> out(mesh.positions.size());
    for (std::size_t i = 0; i < bone_of.size(); ++i) {
        const float* m = &pose[16 * bone_of[i]];
        const float* p = &mesh.positions[3 * i];
        for (int r = 0; r < 3; ++r)
            out[3 * i + r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
    }
    return out;
}

/// The intersecting face pairs (f, g), f < g, sorted, of `positions` (one per input vertex).
std::vector<std::pair<std::uint32_t, std::uint32_t>> intersecting_pairs(
    const dm_deformer* d, const std::vector<float>& positions) {
    std::size_t count = 0;
    dm_status status =
        dm_deformer_find_self_intersections(d, positions.data(), 0, nullptr, 0, &count);
    if (status != DM_STATUS_BUFFER_TOO_SMALL) check(status, "dm_deformer_find_self_intersections");
    std::vector<std::uint32_t> flat(2 * count);
    status = dm_deformer_find_self_intersections(d, positions.data(), 0, flat.data(), count, &count);
    check(status, "dm_deformer_find_self_intersections");
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (std::size_t i = 0; i < count; ++i) pairs.emplace_back(flat[2 * i], flat[2 * i + 1]);
    return pairs;
}

/// Pairs of `result` that are not in `rest` (both sorted).
std::size_t new_pairs(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& result,
                      const std::vector<std::pair<std::uint32_t, std::uint32_t>>& rest) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> extra;
    std::set_difference(result.begin(), result.end(), rest.begin(), rest.end(),
                        std::back_inserter(extra));
    return extra.size();
}

/// Writes the evaluated positions into a copy of OpenMesh's mesh (copies follow originals).
void write_result(const LoadedMesh& loaded, const std::vector<float>& positions,
                  const std::string& path) {
    Mesh mesh = loaded.mesh;
    for (auto vh : mesh.vertices()) {
        const float* p = &positions[3 * loaded.file_vertex[static_cast<std::size_t>(vh.idx())]];
        mesh.set_point(vh, Mesh::Point(p[0], p[1], p[2]));
    }
    write_mesh(mesh, path);
}

/// Prints the fields of the collision report.
void print_report(std::ostream& out, const dm_collision_report& r) {
    out << "collision report: " << r.event_count << " events, " << r.frozen_vertex_count
        << " vertices frozen, smallest delta scale " << r.min_delta_scale << ", "
        << r.candidate_pair_count << " candidate pairs, " << r.excluded_pair_count
        << " excluded (intersecting at rest), " << r.mush_contact_count
        << " in contact in the mush\n"
        << "time: skinning " << r.skinning_ms << " ms, smoothing " << r.smoothing_ms
        << " ms, collisions " << r.collision_ms << " ms\n";
}

}  // namespace

int run_deform(const std::string& mesh_path, const std::string& out_path, std::ostream& out) {
    const LoadedMesh loaded = load_mesh(mesh_path);
    const MeshArrays mesh = mesh_arrays(loaded);
    const Deformer d = create_deformer(mesh);
    const Bounds bounds = bounds_of(mesh);
    const auto joints = joint_positions(bounds);
    std::vector<std::uint32_t> bone_of;
    set_rigid_skin(d.get(), mesh, joints, bone_of);
    dm_settings settings;
    dm_settings_default(&settings);
    settings.resolve_collisions = 1;
    check(dm_deformer_bind(d.get(), &settings), "dm_deformer_bind");

    const std::vector<float> pose = bent_pose(bounds, joints);
    std::vector<float> result(mesh.positions.size());
    check(dm_deformer_evaluate(d.get(), pose.data(), 3, result.data(), 0), "dm_deformer_evaluate");
    write_result(loaded, result, out_path);

    const char* axis_names = "xyz";
    const auto moved = std::count_if(bone_of.begin(), bone_of.end(), [](auto b) { return b != 0; });
    out << "deform: " << mesh_path << " -> " << out_path << '\n'
        << "rig: 2 bones along " << axis_names[bounds.axes_by_extent[0]] << ", " << moved << " of "
        << bone_of.size() << " vertices on the bent bone, 90 degrees about "
        << axis_names[bounds.axes_by_extent[1]] << "; " << settings.smoothing_iterations
        << " smoothing iterations, collision resolution on\n";
    const dm_collision_report report = collision_report(d.get());
    print_report(out, report);
    if (loaded.duplicated_vertex_count())
        out << "note: OpenMesh holds " << loaded.duplicated_vertex_count() << " vertex copies for"
            << " faces at complex edges; OUT is written as OpenMesh holds the mesh, so those"
            << " faces are separate there\n";
    const auto rest = intersecting_pairs(d.get(), mesh.positions);
    const auto result_pairs = intersecting_pairs(d.get(), result);
    const std::size_t added = new_pairs(result_pairs, rest);
    out << "intersecting face pairs: rest " << rest.size() << ", rigid skinning "
        << intersecting_pairs(d.get(), rigid_skinning(mesh, bone_of, pose)).size() << ", result "
        << result_pairs.size() << " (" << added << " not in the rest mesh)\n";
    // The library's guarantee: when the mush is free of contacts, the result adds no pair.
    if (report.mush_contact_count == 0 && added > 0) {
        out << "deform: FAILED: the result has intersections the rest mesh does not have\n";
        return kExitMismatch;
    }
    if (report.mush_contact_count > 0)
        out << "note: the mush itself is in contact at " << report.mush_contact_count
            << " pairs, so new intersections there are not excluded\n";
    return kExitOk;
}

}  // namespace dmom
