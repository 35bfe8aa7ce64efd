// A thin C++ layer over the deltamush C API: an owning handle, status checking that turns
// failures into exceptions carrying dm_last_error_message, and vector-returning queries.
#pragma once

#include <deltamush.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace dmom {

/// A failed C API call: the status and the library's message.
class DeltamushError : public std::runtime_error {
public:
    DeltamushError(dm_status status, const std::string& what)
        : std::runtime_error(what), status_(status) {}
    /// The status the library returned.
    dm_status status() const { return status_; }

private:
    dm_status status_;
};

/// Throws DeltamushError unless `status` is DM_STATUS_OK; `call` names the function.
void check(dm_status status, const char* call);

/// Deletes a deformer through dm_deformer_destroy.
struct DeformerDeleter {
    void operator()(dm_deformer* d) const { dm_deformer_destroy(d); }
};

/// An owned deformer handle.
using Deformer = std::unique_ptr<dm_deformer, DeformerDeleter>;

/// A rest mesh in the C API's layout: packed xyz floats, face sizes and concatenated corners.
struct MeshArrays {
    std::vector<float> positions;
    std::vector<std::uint32_t> face_sizes;
    std::vector<std::uint32_t> face_indices;

    /// Number of vertices.
    std::uint32_t vertex_count() const {
        return static_cast<std::uint32_t>(positions.size() / 3);
    }
};

/// Creates a deformer; `weld_tolerance` replaces the default when given.
Deformer create_deformer(const MeshArrays& mesh, const float* weld_tolerance = nullptr);

/// The default weld tolerance (fraction of the bounding-box diagonal) of dm_mesh_desc_default.
float default_weld_tolerance();

/// dm_deformer_topology.
dm_topology_info topology(const dm_deformer* d);

/// dm_deformer_median_edge_length: the median edge over the rest bounding-box diagonal.
float median_edge_length(const dm_deformer* d);

/// dm_deformer_vertex_neighbors into `out` (resized to the neighbour count).
void vertex_neighbors(const dm_deformer* d, std::uint32_t vertex, std::vector<std::uint32_t>& out);

/// dm_deformer_weld_map for `input_count` input vertices.
std::vector<std::uint32_t> weld_map(const dm_deformer* d, std::size_t input_count);

/// dm_deformer_collision_report.
dm_collision_report collision_report(const dm_deformer* d);

}  // namespace dmom
