//! The C descriptors and result structs, their `*_default()` functions and their
//! conversions to the library's Rust types. Fields are only ever appended.

use crate::settings::{
    CollisionSettings, Settings, SkinningMethod, SmoothingSettings, SmoothingWeights,
};

/// Uniform smoothing weights (value of `dm_settings.smoothing_weights`).
pub const DM_SMOOTHING_UNIFORM: u32 = 0;
/// Clamped cotangent smoothing weights.
pub const DM_SMOOTHING_COTANGENT: u32 = 1;
/// Edge-length smoothing weights.
pub const DM_SMOOTHING_EDGE_LENGTH: u32 = 2;

/// Linear blend skinning (value of `dm_settings.skinning_method`).
pub const DM_SKINNING_LINEAR: u32 = 0;
/// Dual quaternion skinning.
pub const DM_SKINNING_DUAL_QUATERNION: u32 = 1;

/// A vertex-face collision (value of `dm_collision.kind`): `vertices[0]` against the triangle
/// `vertices[1..3]`.
pub const DM_COLLISION_VERTEX_FACE: u32 = 0;
/// An edge-edge collision: edge vertices[0..1] against edge vertices[2..3].
pub const DM_COLLISION_EDGE_EDGE: u32 = 1;

/// The rest mesh of a deformer. Fill with `dm_mesh_desc_default`, then set the fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct dm_mesh_desc {
    /// `sizeof(dm_mesh_desc)`, set by `dm_mesh_desc_default`.
    pub struct_size: u32,
    /// Number of input vertices.
    pub vertex_count: u32,
    /// `vertex_count` xyz float triples, `position_stride` bytes apart. Borrowed for the call.
    pub positions: *const f32,
    /// Bytes between consecutive positions; 0 = packed (12). Default 0.
    pub position_stride: u32,
    /// Number of faces.
    pub face_count: u32,
    /// Corner count of each face (>= 3 for a proper face); NULL = every face is a triangle.
    /// Default NULL.
    pub face_sizes: *const u32,
    /// Input vertex index of every corner, face after face (sum of face sizes, or
    /// 3 * face_count for triangles).
    pub face_indices: *const u32,
    /// Vertices closer than this fraction of the bounding-box diagonal are welded so smoothing
    /// sees one surface across UV seams; < 0 turns welding off. Default 1e-6.
    pub weld_tolerance: f32,
}

/// Fills `desc` with defaults (no vertices, no faces, packed positions, triangles,
/// weld tolerance 1e-6). Does nothing when `desc` is NULL. Thread-safe.
///
/// # Safety
/// `desc` must be NULL or point to a writable `dm_mesh_desc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_mesh_desc_default(desc: *mut dm_mesh_desc) {
    let value = dm_mesh_desc {
        struct_size: size_of::<dm_mesh_desc>() as u32,
        vertex_count: 0,
        positions: std::ptr::null(),
        position_stride: 0,
        face_count: 0,
        face_sizes: std::ptr::null(),
        face_indices: std::ptr::null(),
        weld_tolerance: 1e-6,
    };
    // SAFETY: the caller passes NULL or a writable dm_mesh_desc; NULL is skipped.
    unsafe { write_default(desc, value) };
}

/// Bone influences of every input vertex. Fill with `dm_skin_desc_default`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct dm_skin_desc {
    /// `sizeof(dm_skin_desc)`, set by `dm_skin_desc_default`.
    pub struct_size: u32,
    /// Number of bones (matrices passed to `dm_deformer_evaluate`).
    pub bone_count: u32,
    /// `bone_count` column-major 4x4 float matrices (16 floats each); NULL = identity.
    /// Default NULL.
    pub inverse_bind_matrices: *const f32,
    /// Influences K per vertex (>= 1). Default 4.
    pub influences_per_vertex: u32,
    /// `vertex_count * K` bone indices, vertex after vertex (input vertex order).
    pub bone_indices: *const u32,
    /// `vertex_count * K` non-negative weights, normalised per vertex by the library; a vertex
    /// whose weights are all 0 follows its first bone rigidly.
    pub bone_weights: *const f32,
}

/// Fills `desc` with defaults (no bones, identity inverse binds, 4 influences). Does nothing
/// when `desc` is NULL. Thread-safe.
///
/// # Safety
/// `desc` must be NULL or point to a writable `dm_skin_desc`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_skin_desc_default(desc: *mut dm_skin_desc) {
    let value = dm_skin_desc {
        struct_size: size_of::<dm_skin_desc>() as u32,
        bone_count: 0,
        inverse_bind_matrices: std::ptr::null(),
        influences_per_vertex: 4,
        bone_indices: std::ptr::null(),
        bone_weights: std::ptr::null(),
    };
    // SAFETY: the caller passes NULL or a writable dm_skin_desc; NULL is skipped.
    unsafe { write_default(desc, value) };
}

/// Bind-time settings. Fill with `dm_settings_default`; every field's default is given.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct dm_settings {
    /// `sizeof(dm_settings)`, set by `dm_settings_default`.
    pub struct_size: u32,
    /// Laplacian smoothing iterations; 0 = plain skinning. Default 10.
    pub smoothing_iterations: u32,
    /// Smoothing step λ in (0, 1]. Default 0.5.
    pub smoothing_step: f32,
    /// `DM_SMOOTHING_UNIFORM`, `DM_SMOOTHING_COTANGENT` or `DM_SMOOTHING_EDGE_LENGTH`.
    /// Default uniform.
    pub smoothing_weights: u32,
    /// Non-zero: boundary vertices are not smoothed. Default 0.
    pub pin_boundaries: u32,
    /// NULL or one factor in [0, 1] per input vertex multiplying the smoothing step; copied
    /// by bind. Default NULL.
    pub smoothing_mask: *const f32,
    /// `DM_SKINNING_LINEAR` or `DM_SKINNING_DUAL_QUATERNION`. Default linear.
    pub skinning_method: u32,
    /// Non-zero: resolve self-intersections during evaluation. Default 1.
    pub resolve_collisions: u32,
    /// Gap kept between colliding elements, fraction of the rest bounding-box diagonal; the
    /// quality passes make no move shorter than it. Keep it below the mesh's edge lengths
    /// (relative): faces nearer than it at the start are all candidates. Default 1e-4.
    pub min_separation: f32,
    /// CCD tolerance, fraction of the rest bounding-box diagonal; 0 follows the minimum
    /// separation (max(min_separation, 1e-4): a stopped vertex keeps a gap of one to about two
    /// separations). Negative is rejected. Default 0.
    pub ccd_tolerance: f64,
    /// CCD iteration cap per query (lower = faster, less precise TOI, never unsafe).
    /// Default 10000.
    pub ccd_max_iterations: u32,
    /// Tangential smoothing iterations of the quality pass (checked by CCD). Default 2.
    pub tangential_smoothing_iterations: u32,
    /// Delta-scale smoothing iterations of the quality pass (checked by CCD). Default 2.
    pub scale_smoothing_iterations: u32,
    /// NULL or one value per input vertex; only vertices with a value > 0 take part in
    /// collision resolution (a region of interest). Copied by bind. Default NULL.
    pub collision_mask: *const f32,
    /// Worker threads for evaluation; 0 = all cores. Default 0.
    pub thread_count: u32,
}

/// Fills `s` with the defaults listed on each field of `dm_settings`. Does nothing when `s`
/// is NULL. Thread-safe.
///
/// # Safety
/// `s` must be NULL or point to a writable `dm_settings`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_settings_default(s: *mut dm_settings) {
    let rust = Settings::default();
    let value = dm_settings {
        struct_size: size_of::<dm_settings>() as u32,
        smoothing_iterations: rust.smoothing.iterations,
        smoothing_step: rust.smoothing.step,
        smoothing_weights: match rust.smoothing.weights {
            SmoothingWeights::Uniform => DM_SMOOTHING_UNIFORM,
            SmoothingWeights::Cotangent => DM_SMOOTHING_COTANGENT,
            SmoothingWeights::EdgeLength => DM_SMOOTHING_EDGE_LENGTH,
        },
        pin_boundaries: u32::from(rust.smoothing.pin_boundaries),
        smoothing_mask: std::ptr::null(),
        skinning_method: match rust.skinning {
            SkinningMethod::LinearBlend => DM_SKINNING_LINEAR,
            SkinningMethod::DualQuaternion => DM_SKINNING_DUAL_QUATERNION,
        },
        resolve_collisions: u32::from(rust.collisions.enabled),
        min_separation: rust.collisions.min_separation,
        ccd_tolerance: rust.collisions.ccd_tolerance,
        ccd_max_iterations: rust.collisions.ccd_max_iterations,
        tangential_smoothing_iterations: rust.collisions.tangential_smoothing_iterations,
        scale_smoothing_iterations: rust.collisions.scale_smoothing_iterations,
        collision_mask: std::ptr::null(),
        thread_count: rust.thread_count,
    };
    // SAFETY: the caller passes NULL or a writable dm_settings; NULL is skipped.
    unsafe { write_default(s, value) };
}

/// Errors of converting `dm_settings` into [`Settings`].
pub fn settings_from_c(
    s: &dm_settings,
    smoothing_mask: Option<Vec<f32>>,
    collision_mask: Option<Vec<f32>>,
) -> Result<Settings, super::guard::FfiError> {
    use super::guard::FfiError;
    use super::status::dm_status::{DM_STATUS_INVALID_ARGUMENT, DM_STATUS_NON_FINITE};
    let invalid = |message: String| FfiError::new(DM_STATUS_INVALID_ARGUMENT, message);
    if !(s.smoothing_step.is_finite()
        && s.min_separation.is_finite()
        && s.ccd_tolerance.is_finite())
    {
        return Err(FfiError::new(
            DM_STATUS_NON_FINITE,
            "settings: smoothing_step, min_separation or ccd_tolerance is not finite",
        ));
    }
    if !(s.smoothing_step > 0.0 && s.smoothing_step <= 1.0) {
        return Err(invalid(format!(
            "settings->smoothing_step = {} is not in (0, 1]",
            s.smoothing_step
        )));
    }
    if s.min_separation < 0.0 || s.ccd_tolerance < 0.0 {
        return Err(invalid(format!(
            "settings: min_separation = {} and ccd_tolerance = {} (0 = follow the separation) \
             must be >= 0",
            s.min_separation, s.ccd_tolerance
        )));
    }
    let weights = match s.smoothing_weights {
        DM_SMOOTHING_UNIFORM => SmoothingWeights::Uniform,
        DM_SMOOTHING_COTANGENT => SmoothingWeights::Cotangent,
        DM_SMOOTHING_EDGE_LENGTH => SmoothingWeights::EdgeLength,
        other => {
            return Err(invalid(format!(
                "settings->smoothing_weights = {other} is unknown"
            )));
        }
    };
    let skinning = match s.skinning_method {
        DM_SKINNING_LINEAR => SkinningMethod::LinearBlend,
        DM_SKINNING_DUAL_QUATERNION => SkinningMethod::DualQuaternion,
        other => {
            return Err(invalid(format!(
                "settings->skinning_method = {other} is unknown"
            )));
        }
    };
    Ok(Settings {
        smoothing: SmoothingSettings {
            iterations: s.smoothing_iterations,
            step: s.smoothing_step,
            weights,
            pin_boundaries: s.pin_boundaries != 0,
            mask: smoothing_mask,
        },
        skinning,
        collisions: CollisionSettings {
            enabled: s.resolve_collisions != 0,
            min_separation: s.min_separation,
            ccd_tolerance: s.ccd_tolerance,
            ccd_max_iterations: s.ccd_max_iterations,
            tangential_smoothing_iterations: s.tangential_smoothing_iterations,
            scale_smoothing_iterations: s.scale_smoothing_iterations,
            mask: collision_mask,
        },
        thread_count: s.thread_count,
    })
}

/// Topology of a deformer's welded rest mesh (`dm_deformer_topology`). Set `struct_size` to
/// `sizeof(dm_topology_info)` before the call.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct dm_topology_info {
    /// `sizeof(dm_topology_info)`, set by the caller.
    pub struct_size: u32,
    /// Welded vertices.
    pub vertex_count: u32,
    /// Distinct undirected polygon edges.
    pub edge_count: u32,
    /// Faces as given (degenerate ones included).
    pub face_count: u32,
    /// Edges with one incident face.
    pub boundary_edge_count: u32,
    /// Edges with three or more incident faces.
    pub nonmanifold_edge_count: u32,
    /// Input vertices.
    pub input_vertex_count: u32,
    /// Triangles of the triangulation used for collisions.
    pub triangle_count: u32,
    /// Closed loops of boundary edges.
    pub boundary_loop_count: u32,
    /// Non-manifold vertices (bowties, or on a non-manifold edge).
    pub nonmanifold_vertex_count: u32,
    /// Welded vertices used by no face.
    pub isolated_vertex_count: u32,
    /// Faces with fewer than 3 distinct welded vertices or zero area.
    pub degenerate_face_count: u32,
}

/// Figures of the last evaluation (`dm_deformer_collision_report`). Set `struct_size` to
/// `sizeof(dm_collision_report)` before the call.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct dm_collision_report {
    /// `sizeof(dm_collision_report)`, set by the caller.
    pub struct_size: u32,
    /// Collision events resolved.
    pub event_count: u32,
    /// Vertices frozen short of a contact.
    pub frozen_vertex_count: u32,
    /// Smallest per-vertex delta scale (1 = no delta was shortened).
    pub min_delta_scale: f32,
    /// Candidate pairs from the broad phase.
    pub candidate_pair_count: u32,
    /// Candidates excluded because every face pair they could change intersects at rest.
    pub excluded_pair_count: u32,
    /// Pairs in contact in the mush, closer than a sixteenth of the minimum separation:
    /// their vertices keep the mush position (delta scale 0).
    pub mush_contact_count: u32,
    /// Milliseconds spent skinning in the last evaluation.
    pub skinning_ms: f64,
    /// Milliseconds spent smoothing and restoring deltas.
    pub smoothing_ms: f64,
    /// Milliseconds spent resolving collisions.
    pub collision_ms: f64,
}

/// One collision event of the last evaluation (`dm_deformer_collisions`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct dm_collision {
    /// `DM_COLLISION_VERTEX_FACE` or `DM_COLLISION_EDGE_EDGE`.
    pub kind: u32,
    /// Welded vertex ids, in the order the kind describes.
    pub vertices: [u32; 4],
    /// Global sweep time of the event in [0, 1].
    pub time: f32,
}

/// Options of a standalone CCD query. Fill with `dm_ccd_options_default`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct dm_ccd_options {
    /// `sizeof(dm_ccd_options)`, set by `dm_ccd_options_default`.
    pub struct_size: u32,
    /// Distances up to this count as contact (absolute units, >= 0). Default 0.
    pub min_separation: f64,
    /// Root-finder tolerance (absolute units, > 0). Default 1e-6.
    pub tolerance: f64,
    /// Cap on boxes examined; reaching it reports a conservative hit. 0 = unlimited.
    /// Default 1000000.
    pub max_iterations: u64,
    /// End of the time interval, in (0, 1]. Default 1.
    pub t_max: f64,
}

/// Fills `o` with the defaults listed on each field of `dm_ccd_options`. Does nothing when
/// `o` is NULL. Thread-safe.
///
/// # Safety
/// `o` must be NULL or point to a writable `dm_ccd_options`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_ccd_options_default(o: *mut dm_ccd_options) {
    let rust = crate::ccd::narrow::CcdOptions::default();
    let value = dm_ccd_options {
        struct_size: size_of::<dm_ccd_options>() as u32,
        min_separation: rust.min_separation,
        tolerance: rust.tolerance,
        max_iterations: rust.max_iterations,
        t_max: rust.t_max,
    };
    // SAFETY: the caller passes NULL or a writable dm_ccd_options; NULL is skipped.
    unsafe { write_default(o, value) };
}

/// Writes a default value unless `ptr` is NULL (the `*_default()` functions cannot fail).
///
/// # Safety
/// `ptr` must be NULL or point to a writable `T`.
unsafe fn write_default<T>(ptr: *mut T, value: T) {
    if !ptr.is_null() && (ptr as usize).is_multiple_of(align_of::<T>()) {
        // SAFETY: non-NULL, aligned, writable per the caller's contract.
        unsafe { ptr.write(value) };
    }
}
