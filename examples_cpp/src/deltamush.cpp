#include "deltamush.hpp"

namespace dmom {

void check(dm_status status, const char* call) {
    if (status == DM_STATUS_OK) return;
    std::string message(dm_last_error_message(nullptr, 0) + 1, '\0');
    message.resize(dm_last_error_message(message.data(), message.size()));
    throw DeltamushError(status, std::string(call) + " failed: " + dm_status_name(status) +
                                     ": " + message);
}

Deformer create_deformer(const MeshArrays& mesh, const float* weld_tolerance) {
    dm_mesh_desc desc;
    dm_mesh_desc_default(&desc);
    desc.vertex_count = mesh.vertex_count();
    desc.positions = mesh.positions.data();
    desc.face_count = static_cast<std::uint32_t>(mesh.face_sizes.size());
    desc.face_sizes = mesh.face_sizes.data();
    desc.face_indices = mesh.face_indices.data();
    if (weld_tolerance) desc.weld_tolerance = *weld_tolerance;
    dm_deformer* raw = nullptr;
    check(dm_deformer_create(&desc, &raw), "dm_deformer_create");
    return Deformer(raw);
}

float default_weld_tolerance() {
    dm_mesh_desc desc;
    dm_mesh_desc_default(&desc);
    return desc.weld_tolerance;
}

dm_topology_info topology(const dm_deformer* d) {
    dm_topology_info info{};
    info.struct_size = sizeof info;
    check(dm_deformer_topology(d, &info), "dm_deformer_topology");
    return info;
}

float median_edge_length(const dm_deformer* d) {
    float median = 0.0f;
    check(dm_deformer_median_edge_length(d, &median), "dm_deformer_median_edge_length");
    return median;
}

void vertex_neighbors(const dm_deformer* d, std::uint32_t vertex, std::vector<std::uint32_t>& out) {
    std::size_t count = 0;
    out.resize(out.capacity() > 0 ? out.capacity() : 16);
    dm_status status = dm_deformer_vertex_neighbors(d, vertex, out.data(), out.size(), &count);
    if (status == DM_STATUS_BUFFER_TOO_SMALL) {
        out.resize(count);
        status = dm_deformer_vertex_neighbors(d, vertex, out.data(), out.size(), &count);
    }
    check(status, "dm_deformer_vertex_neighbors");
    out.resize(count);
}

std::vector<std::uint32_t> weld_map(const dm_deformer* d, std::size_t input_count) {
    std::vector<std::uint32_t> map(input_count);
    check(dm_deformer_weld_map(d, map.data(), map.size()), "dm_deformer_weld_map");
    return map;
}

dm_collision_report collision_report(const dm_deformer* d) {
    dm_collision_report report{};
    report.struct_size = sizeof report;
    check(dm_deformer_collision_report(d, &report), "dm_deformer_collision_report");
    return report;
}

}  // namespace dmom
