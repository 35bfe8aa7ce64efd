// The header compiles as C++17 (extern "C", a 32-bit status enum) and links from C++.
#include "deltamush.h"

#include <cstdio>
#include <cstring>
#include <type_traits>

static_assert(sizeof(dm_status) == 4, "dm_status is 32 bits");
static_assert(DM_STATUS_OK == 0, "DM_STATUS_OK is 0");
static_assert(std::is_standard_layout<dm_mesh_desc>::value, "descriptors are plain C structs");
static_assert(std::is_standard_layout<dm_settings>::value, "descriptors are plain C structs");

int main() {
    int failed = 0;
    if ((dm_version() >> 16) != DM_VERSION_MAJOR) failed++;
    if (std::strcmp(dm_status_name(DM_STATUS_NULL_POINTER), "DM_STATUS_NULL_POINTER") != 0) failed++;

    const float positions[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint32_t indices[] = {0, 1, 2};
    dm_mesh_desc desc;
    dm_mesh_desc_default(&desc);
    desc.vertex_count = 3;
    desc.positions = positions;
    desc.face_count = 1;
    desc.face_indices = indices;
    dm_deformer *deformer = nullptr;
    if (dm_deformer_create(&desc, &deformer) != DM_STATUS_OK || deformer == nullptr) failed++;
    dm_topology_info info{};
    info.struct_size = sizeof info;
    if (dm_deformer_topology(deformer, &info) != DM_STATUS_OK || info.vertex_count != 3 ||
        info.edge_count != 3 || info.boundary_edge_count != 3)
        failed++;
    dm_deformer_destroy(deformer);
    std::printf("%d passed, %d failed\n", failed == 0 ? 1 : 0, failed == 0 ? 0 : 1);
    return failed == 0 ? 0 : 1;
}
