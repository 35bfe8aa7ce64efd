//! `dm_deformer_*`: create, skin, bind, evaluate and query a deformer.
//!
//! Thread safety of every function here: distinct deformers may be used concurrently from
//! different threads; one deformer must be used by one thread at a time (functions taking a
//! `const dm_deformer *` may run concurrently with each other on the same deformer).

use glam::{Mat4, Vec3};

use super::guard::{FfiError, call};
use super::io;
use super::status::dm_status;
use super::types::{
    DM_COLLISION_EDGE_EDGE, DM_COLLISION_VERTEX_FACE, dm_collision, dm_collision_report,
    dm_mesh_desc, dm_settings, dm_skin_desc, dm_topology_info,
};
use crate::deformer::Deformer;
use crate::skinning::{Skeleton, Skin, rigid_weights};
use crate::sweep::CollisionKind;
use crate::topology::FaceList;

/// An opaque deformer: the rest mesh, its skin and binding, and buffers reused by evaluation.
pub struct dm_deformer {
    inner: Deformer,
    /// Caller's positions or points, unpacked from their stride.
    input: Vec<Vec3>,
    /// Joint world matrices of the current call.
    bones: Vec<Mat4>,
    /// Evaluation result before it is written with the caller's stride.
    output: Vec<Vec3>,
}

/// Borrows the deformer behind a handle.
///
/// # Safety
/// `d` must be NULL or a live handle from `dm_deformer_create`, not used by another thread.
unsafe fn handle<'a>(d: *mut dm_deformer) -> Result<&'a mut dm_deformer, FfiError> {
    io::check_pointer(d.cast_const(), "deformer")?;
    // SAFETY: non-NULL; the caller guarantees a live, exclusively used handle.
    Ok(unsafe { &mut *d })
}

/// Borrows the deformer behind a const handle.
///
/// # Safety
/// `d` must be NULL or a live handle from `dm_deformer_create`.
unsafe fn handle_ref<'a>(d: *const dm_deformer) -> Result<&'a dm_deformer, FfiError> {
    io::check_pointer(d, "deformer")?;
    // SAFETY: non-NULL; the caller guarantees a live handle not being mutated.
    Ok(unsafe { &*d })
}

/// Creates a deformer for the rest mesh `desc` and stores it in `*out`. Welds vertices,
/// builds the topology (odd topology is recorded, never fatal) and copies what it needs: the
/// caller's buffers are only read during the call. Destroy it with `dm_deformer_destroy`.
/// Errors: NULL pointers, too-small `struct_size`, NaN/Inf positions or weld tolerance, a
/// bad stride, face indices out of range, face sizes that disagree.
///
/// # Safety
/// `desc` must point to a valid `dm_mesh_desc` whose buffers hold what its counts say; `out`
/// must point to a writable `dm_deformer *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_create(
    desc: *const dm_mesh_desc,
    out: *mut *mut dm_deformer,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let desc = unsafe { io::descriptor(desc, "desc")? };
        io::check_pointer(out.cast_const(), "out")?;
        let mut positions = Vec::new();
        // SAFETY: `positions` holds `vertex_count` records of `position_stride` bytes.
        unsafe {
            io::read_positions(
                desc.positions,
                desc.position_stride,
                desc.vertex_count as usize,
                &mut positions,
                "desc->positions",
            )?
        };
        let sizes = if desc.face_sizes.is_null() {
            None // every face is a triangle
        } else {
            // SAFETY: a non-NULL `face_sizes` holds `face_count` sizes.
            Some(unsafe {
                io::slice(
                    desc.face_sizes,
                    desc.face_count as usize,
                    "desc->face_sizes",
                )?
            })
        };
        let index_count = match sizes {
            Some(sizes) => sizes.iter().map(|&s| s as usize).sum(),
            None => 3 * desc.face_count as usize,
        };
        // SAFETY: `face_indices` holds one index per corner (the sum of the face sizes).
        let indices = unsafe { io::slice(desc.face_indices, index_count, "desc->face_indices")? };
        if desc.weld_tolerance.is_nan() {
            return Err(FfiError::new(
                dm_status::DM_STATUS_NON_FINITE,
                "desc->weld_tolerance is NaN",
            ));
        }
        let inner = Deformer::new(&positions, FaceList { sizes, indices }, desc.weld_tolerance)?;
        let boxed = Box::new(dm_deformer {
            inner,
            input: positions,
            bones: Vec::new(),
            output: Vec::new(),
        });
        // SAFETY: `out` was checked non-NULL and aligned; writable per the contract.
        unsafe { out.write(Box::into_raw(boxed)) };
        Ok(())
    })
}

/// Destroys a deformer. `dm_deformer_destroy(NULL)` does nothing.
///
/// # Safety
/// `d` must be NULL or a live handle from `dm_deformer_create`, not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_destroy(d: *mut dm_deformer) {
    if d.is_null() {
        return;
    }
    let _ = call(|| {
        // SAFETY: the handle came from Box::into_raw in dm_deformer_create and is not used again.
        drop(unsafe { Box::from_raw(d) });
        Ok(())
    });
}

/// Sets the skin: bone count, inverse bind matrices and K influences per input vertex.
/// The deformer must be bound (again) afterwards. Errors: NULL pointers, too-small
/// `struct_size`, zero influences, bone indices out of range, NaN/Inf or negative weights,
/// NaN/Inf matrices.
///
/// # Safety
/// `d` must be a live handle; `skin` a valid `dm_skin_desc` whose arrays hold
/// `vertex_count * influences_per_vertex` entries (and `16 * bone_count` matrix floats).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_set_skin(
    d: *mut dm_deformer,
    skin: *const dm_skin_desc,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let (d, skin) = unsafe { (handle(d)?, io::descriptor(skin, "skin")?) };
        let n = d.inner.input_vertex_count();
        let k = skin.influences_per_vertex as usize;
        if k == 0 {
            return Err(FfiError::new(
                dm_status::DM_STATUS_INVALID_ARGUMENT,
                "skin->influences_per_vertex is 0",
            ));
        }
        let inverse_bind = if skin.inverse_bind_matrices.is_null() {
            None
        } else {
            let mut matrices = Vec::new();
            // SAFETY: `inverse_bind_matrices` holds 16 * bone_count floats.
            unsafe {
                io::read_matrices(
                    skin.inverse_bind_matrices,
                    skin.bone_count as usize,
                    &mut matrices,
                    "skin->inverse_bind_matrices",
                )?
            };
            Some(matrices)
        };
        // SAFETY: the index and weight arrays hold n * k entries each.
        let (indices, weights) = unsafe {
            (
                io::slice(skin.bone_indices, n * k, "skin->bone_indices")?,
                io::slice(skin.bone_weights, n * k, "skin->bone_weights")?,
            )
        };
        let skin = Skin::new(
            n,
            skin.bone_count as usize,
            inverse_bind,
            k,
            indices.to_vec(),
            weights.to_vec(),
        )?;
        d.inner.set_skin(skin)?;
        Ok(())
    })
}

/// Binds the deformer with `settings`: precomputes the smoothing operator, the rest mush,
/// its frames and the delta vectors, and the collision state. Masks are copied. Errors: NULL
/// pointers, too-small `struct_size`, out-of-range settings, NaN/Inf values.
///
/// # Safety
/// `d` must be a live handle; `settings` a valid `dm_settings` whose masks are NULL or hold
/// one float per input vertex.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_bind(
    d: *mut dm_deformer,
    settings: *const dm_settings,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let (d, s) = unsafe { (handle(d)?, io::descriptor(settings, "settings")?) };
        let n = d.inner.input_vertex_count();
        // SAFETY: each mask is NULL or holds n floats.
        let (smoothing_mask, collision_mask) = unsafe {
            (
                optional_mask(s.smoothing_mask, n, "settings->smoothing_mask")?,
                optional_mask(s.collision_mask, n, "settings->collision_mask")?,
            )
        };
        let settings = super::types::settings_from_c(s, smoothing_mask, collision_mask)?;
        d.inner.bind(&settings)?;
        Ok(())
    })
}

/// Copies an optional per-vertex mask, checking its values are finite.
///
/// # Safety
/// `ptr` must be NULL or point to `n` floats.
unsafe fn optional_mask(
    ptr: *const f32,
    n: usize,
    argument: &str,
) -> Result<Option<Vec<f32>>, FfiError> {
    if ptr.is_null() {
        return Ok(None);
    }
    // SAFETY: forwarded contract.
    let values = unsafe { io::slice(ptr, n, argument)? };
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(FfiError::new(
            dm_status::DM_STATUS_NON_FINITE,
            format!("{argument}[{i}] is not finite"),
        ));
    }
    Ok(Some(values.to_vec()))
}

/// Evaluates a pose. `bone_matrices` holds `bone_count` joint world matrices (column-major
/// 4x4 floats); the skinning matrix of bone j is `world_j * inverse_bind_j`. Writes one
/// position per input vertex to `out_positions`, `out_stride` bytes apart (0 = packed),
/// welded duplicates identically. Allocates nothing once warmed up. Errors: NULL pointers,
/// not bound, no skin, a bone count that differs from the skin's, NaN/Inf matrices, finite
/// matrices so large that a position overflows single precision (`DM_STATUS_NON_FINITE`;
/// nothing is written), a bad stride.
///
/// # Safety
/// `d` must be a live handle; `bone_matrices` must hold `16 * bone_count` floats;
/// `out_positions` room for `vertex_count` records of `out_stride` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_evaluate(
    d: *mut dm_deformer,
    bone_matrices: *const f32,
    bone_count: u32,
    out_positions: *mut f32,
    out_stride: u32,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle(d)? };
        let evaluate = |inner: &mut Deformer,
                        _: &mut Vec<Vec3>,
                        bones: &mut Vec<Mat4>,
                        output: &mut [Vec3]| {
            // SAFETY: `bone_matrices` holds 16 * bone_count floats.
            unsafe {
                io::read_matrices(bone_matrices, bone_count as usize, bones, "bone_matrices")?
            };
            Ok(inner.evaluate(bones, output)?)
        };
        // SAFETY: `out_positions` has room for every input vertex.
        unsafe { evaluate_into(d, out_positions, out_stride, evaluate) }
    })
}

/// Evaluates from points already deformed by the host (one per input vertex, `in_stride`
/// bytes apart; 0 = packed): smooths them, restores the deltas and resolves collisions.
/// Writes like `dm_deformer_evaluate`. Errors: NULL pointers, not bound, NaN/Inf points,
/// finite points so large that the result overflows single precision
/// (`DM_STATUS_NON_FINITE`; nothing is written), bad strides.
///
/// # Safety
/// `d` must be a live handle; `deformed_points` must hold `vertex_count` records of
/// `in_stride` bytes; `out_positions` room for as many of `out_stride` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_evaluate_points(
    d: *mut dm_deformer,
    deformed_points: *const f32,
    in_stride: u32,
    out_positions: *mut f32,
    out_stride: u32,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle(d)? };
        let evaluate = |inner: &mut Deformer,
                        input: &mut Vec<Vec3>,
                        _: &mut Vec<Mat4>,
                        output: &mut [Vec3]| {
            let n = inner.input_vertex_count();
            // SAFETY: `deformed_points` holds n records of `in_stride` bytes.
            unsafe { io::read_positions(deformed_points, in_stride, n, input, "deformed_points")? };
            Ok(inner.evaluate_points(input, output)?)
        };
        // SAFETY: `out_positions` has room for every input vertex.
        unsafe { evaluate_into(d, out_positions, out_stride, evaluate) }
    })
}

/// Checks the caller's output buffer and stride, runs `evaluate` (which reads the caller's
/// input into the handle's buffers and evaluates into its output buffer), then writes the
/// result with the caller's stride.
///
/// # Safety
/// `out_positions` must have room for every input vertex at `out_stride` bytes each.
unsafe fn evaluate_into(
    d: &mut dm_deformer,
    out_positions: *mut f32,
    out_stride: u32,
    evaluate: impl FnOnce(
        &mut Deformer,
        &mut Vec<Vec3>,
        &mut Vec<Mat4>,
        &mut [Vec3],
    ) -> Result<(), FfiError>,
) -> Result<(), FfiError> {
    io::check_pointer(out_positions.cast_const(), "out_positions")?;
    io::position_stride(out_stride, "out_stride")?;
    let dm_deformer {
        inner,
        input,
        bones,
        output,
    } = d;
    output.resize(inner.input_vertex_count(), Vec3::ZERO);
    evaluate(inner, input, bones, output)?;
    // SAFETY: forwarded contract.
    unsafe { io::write_positions(out_positions, out_stride, output, "out_positions") }
}

/// Writes the figures of the last evaluation (events, frozen vertices, smallest delta scale,
/// candidate, excluded and mush-contact pairs, timings). Before any evaluation every count
/// is 0. Set `out->struct_size = sizeof(dm_collision_report)` first.
///
/// # Safety
/// `d` must be a live handle; `out` a writable `dm_collision_report`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_collision_report(
    d: *const dm_deformer,
    out: *mut dm_collision_report,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let (d, out) = unsafe { (handle_ref(d)?, io::out_descriptor(out, "out")?) };
        let r = d.inner.report();
        let count = |v: u64| u32::try_from(v).unwrap_or(u32::MAX);
        *out = dm_collision_report {
            struct_size: out.struct_size,
            event_count: count(r.event_count),
            frozen_vertex_count: count(r.frozen_vertex_count),
            min_delta_scale: r.min_delta_scale,
            candidate_pair_count: count(r.candidate_pair_count),
            excluded_pair_count: count(r.excluded_pair_count),
            mush_contact_count: count(r.mush_contact_count),
            skinning_ms: r.skinning_ms,
            smoothing_ms: r.smoothing_ms,
            collision_ms: r.collision_ms,
        };
        Ok(())
    })
}

/// Lists the collision events of the last evaluation in the order they were resolved.
/// `*count` receives the number of events; with `out` NULL only the count is written (a size
/// query); with too small a `capacity`, the first `capacity` events are written and
/// `DM_STATUS_BUFFER_TOO_SMALL` is returned.
///
/// # Safety
/// `d` must be a live handle; `out` NULL or room for `capacity` `dm_collision`; `count` a
/// writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_collisions(
    d: *const dm_deformer,
    out: *mut dm_collision,
    capacity: usize,
    count: *mut usize,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle_ref(d)? };
        let events: Vec<dm_collision> = d
            .inner
            .collisions()
            .iter()
            .map(|c| dm_collision {
                kind: match c.kind {
                    CollisionKind::VertexFace => DM_COLLISION_VERTEX_FACE,
                    CollisionKind::EdgeEdge => DM_COLLISION_EDGE_EDGE,
                },
                vertices: c.vertices,
                time: c.time,
            })
            .collect();
        // SAFETY: forwarded contract of this function.
        unsafe { io::write_list(&events, out, capacity, count, "out") }
    })
}

/// Writes the per-vertex delta scales of the last evaluation (1 = the full delta, smaller =
/// shortened to avoid a collision). `count` is either the welded vertex count (one value per
/// welded id, as in collision queries) or the input vertex count (one per input vertex);
/// the two agree when nothing was welded. Other counts fail with `DM_STATUS_COUNT_MISMATCH`.
///
/// # Safety
/// `d` must be a live handle; `out` room for `count` floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_delta_scales(
    d: *const dm_deformer,
    out: *mut f32,
    count: usize,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle_ref(d)? };
        let scales = d.inner.delta_scales();
        let weld_map = &d.inner.topology().weld_map;
        // SAFETY: `out` has room for `count` floats.
        let out = unsafe { io::slice_mut(out, count, "out")? };
        if count == scales.len() {
            out.copy_from_slice(scales);
        } else if count == weld_map.len() {
            for (o, &w) in out.iter_mut().zip(weld_map) {
                *o = scales[w as usize];
            }
        } else {
            return Err(FfiError::new(
                dm_status::DM_STATUS_COUNT_MISMATCH,
                format!(
                    "count = {count}: expected {} (welded) or {} (input vertices)",
                    scales.len(),
                    weld_map.len()
                ),
            ));
        }
        Ok(())
    })
}

/// Finds the pairs of faces that intersect when the input vertices are at `positions` (one per
/// input vertex, `stride` bytes apart; pass the output of evaluate, or the rest positions).
/// Pairs sharing a welded vertex are skipped; decisions use exact predicates. Writes pairs
/// `(f, g)`, `f < g`, input face indices, sorted, as `2 * n` integers; `*count` receives the
/// number of pairs n (size query with `out_face_pairs` NULL; `DM_STATUS_BUFFER_TOO_SMALL` when
/// `capacity`, counted in pairs, is too small).
///
/// # Safety
/// `d` must be a live handle; `positions` must hold `vertex_count` records of `stride`
/// bytes; `out_face_pairs` NULL or room for `2 * capacity` integers; `count` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_find_self_intersections(
    d: *const dm_deformer,
    positions: *const f32,
    stride: u32,
    out_face_pairs: *mut u32,
    capacity: usize,
    count: *mut usize,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle_ref(d)? };
        let topology = d.inner.topology();
        let mut input = Vec::new();
        // SAFETY: `positions` holds one record per input vertex.
        unsafe {
            io::read_positions(
                positions,
                stride,
                topology.weld_map.len(),
                &mut input,
                "positions",
            )?
        };
        let welded: Vec<Vec3> = topology
            .representatives
            .iter()
            .map(|&r| input[r as usize])
            .collect();
        let pairs = crate::intersections::find_self_intersections(topology, &welded);
        // SAFETY: forwarded contract; [u32; 2] has the alignment of u32.
        unsafe {
            io::write_list(
                &pairs,
                out_face_pairs.cast::<[u32; 2]>(),
                capacity,
                count,
                "out_face_pairs",
            )
        }
    })
}

/// Writes the topology of the welded rest mesh. Set `out->struct_size =
/// sizeof(dm_topology_info)` first.
///
/// # Safety
/// `d` must be a live handle; `out` a writable `dm_topology_info`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_topology(
    d: *const dm_deformer,
    out: *mut dm_topology_info,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let (d, out) = unsafe { (handle_ref(d)?, io::out_descriptor(out, "out")?) };
        let s = d.inner.topology().summary();
        let count = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
        *out = dm_topology_info {
            struct_size: out.struct_size,
            vertex_count: count(s.vertex_count),
            edge_count: count(s.edge_count),
            face_count: count(s.face_count),
            boundary_edge_count: count(s.boundary_edge_count),
            nonmanifold_edge_count: count(s.nonmanifold_edge_count),
            input_vertex_count: count(s.input_vertex_count),
            triangle_count: count(s.triangle_count),
            boundary_loop_count: count(s.boundary_loop_count),
            nonmanifold_vertex_count: count(s.nonmanifold_vertex_count),
            isolated_vertex_count: count(s.isolated_vertex_count),
            degenerate_face_count: count(s.degenerate_face_count),
        };
        Ok(())
    })
}

/// Writes the median polygon edge length of the welded rest mesh as a fraction of the rest
/// bounding-box diagonal, like every relative setting (the upper middle length for an even
/// count; 0 without edges or with a zero diagonal). Keep
/// `dm_settings.min_separation` below it: a larger gap makes nearly every face a collision
/// candidate of faces a few rings away, and a frame can take seconds to minutes. Since 1.1.
///
/// # Safety
/// `d` must be a live handle; `out` a writable `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_median_edge_length(
    d: *const dm_deformer,
    out: *mut f32,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle_ref(d)? };
        let median = d.inner.topology().median_edge_length();
        // SAFETY: forwarded contract of this function.
        unsafe { io::write_out(out, median, "out") }
    })
}

/// Lists the neighbours (welded ids, ascending) of welded vertex `vertex` through polygon
/// edges. `*count` receives their number (size query with `out` NULL;
/// `DM_STATUS_BUFFER_TOO_SMALL` when `capacity` is too small). Errors: `vertex` out of range.
///
/// # Safety
/// `d` must be a live handle; `out` NULL or room for `capacity` integers; `count` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_vertex_neighbors(
    d: *const dm_deformer,
    vertex: u32,
    out: *mut u32,
    capacity: usize,
    count: *mut usize,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle_ref(d)? };
        let topology = d.inner.topology();
        if vertex as usize >= topology.vertex_count() {
            return Err(FfiError::new(
                dm_status::DM_STATUS_INDEX_OUT_OF_RANGE,
                format!(
                    "vertex = {vertex}, the mesh has {} welded vertices",
                    topology.vertex_count()
                ),
            ));
        }
        // SAFETY: forwarded contract of this function.
        unsafe { io::write_list(topology.neighbors(vertex), out, capacity, count, "out") }
    })
}

/// Writes the welded id of every input vertex. `count` must equal the input vertex count.
///
/// # Safety
/// `d` must be a live handle; `out` room for `count` integers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_deformer_weld_map(
    d: *const dm_deformer,
    out: *mut u32,
    count: usize,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { handle_ref(d)? };
        let map = &d.inner.topology().weld_map;
        if count != map.len() {
            return Err(FfiError::new(
                dm_status::DM_STATUS_COUNT_MISMATCH,
                format!("count = {count}, the mesh has {} input vertices", map.len()),
            ));
        }
        // SAFETY: `out` has room for `count` integers.
        unsafe { io::slice_mut(out, count, "out")? }.copy_from_slice(map);
        Ok(())
    })
}

/// Computes rigid skin weights (one influence per vertex, weight 1) from a skeleton: each of
/// the `vertex_count` rest positions follows the bone (segment from a joint's parent to the
/// joint) nearest to it. `joint_positions` holds `joint_count` xyz triples, `parents` the
/// parent of each joint (-1 for a root). Writes a bone index per vertex to
/// `out_bone_indices`; use them with weights of 1 and `influences_per_vertex = 1`.
/// Thread-safe. Errors: NULL pointers, no joints, NaN/Inf, parents out of range.
///
/// # Safety
/// The arrays must hold what the counts say; `out_bone_indices` room for `vertex_count` integers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_skeleton_rigid_weights(
    joint_positions: *const f32,
    parents: *const i32,
    joint_count: u32,
    rest_positions: *const f32,
    rest_stride: u32,
    vertex_count: u32,
    out_bone_indices: *mut u32,
) -> dm_status {
    call(|| {
        let mut joints = Vec::new();
        let mut rest = Vec::new();
        // SAFETY: forwarded contract of this function: counts describe the arrays.
        let (parents, out) = unsafe {
            io::read_positions(
                joint_positions,
                0,
                joint_count as usize,
                &mut joints,
                "joint_positions",
            )?;
            io::read_positions(
                rest_positions,
                rest_stride,
                vertex_count as usize,
                &mut rest,
                "rest_positions",
            )?;
            (
                io::slice(parents, joint_count as usize, "parents")?,
                io::slice_mut(out_bone_indices, vertex_count as usize, "out_bone_indices")?,
            )
        };
        let skeleton = Skeleton {
            joint_positions: joints,
            parents: parents.to_vec(),
        };
        let (indices, _weights) = rigid_weights(&rest, &skeleton)?;
        out.copy_from_slice(&indices);
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn handles_can_move_between_threads() {
        fn is_send<T: Send>() {}
        is_send::<super::dm_deformer>();
    }
}
