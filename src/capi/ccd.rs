//! `dm_ccd_*`: standalone continuous collision detection queries.
//!
//! Thread-safe: these functions keep no state.

use std::ffi::c_int;

use glam::DVec3;

use super::guard::{FfiError, call};
use super::io;
use super::status::dm_status;
use super::types::dm_ccd_options;
use crate::ccd::narrow::{CcdOptions, CcdResult, edge_edge_ccd, vertex_face_ccd};

/// Reads the four points of one time (12 doubles), failing on NaN or infinity.
///
/// # Safety
/// `ptr` must be NULL or point to 12 doubles.
unsafe fn read_points(ptr: *const f64, argument: &str) -> Result<[DVec3; 4], FfiError> {
    // SAFETY: forwarded contract: 12 doubles.
    let v = unsafe { io::slice(ptr, 12, argument)? };
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(FfiError::new(
            dm_status::DM_STATUS_NON_FINITE,
            format!("{argument}[{i}] = {} is not finite", v[i]),
        ));
    }
    Ok(std::array::from_fn(|k| {
        DVec3::from_slice(&v[3 * k..3 * k + 3])
    }))
}

/// Runs one query after checking every argument; writes `hit` and `toi` only on success.
///
/// # Safety
/// As for `dm_ccd_vertex_face`.
unsafe fn query(
    t0: *const f64,
    t1: *const f64,
    options: *const dm_ccd_options,
    hit: *mut c_int,
    toi: *mut f64,
    narrow: fn([DVec3; 4], [DVec3; 4], &CcdOptions) -> CcdResult,
) -> dm_status {
    call(|| {
        // SAFETY: forwarded contract of the public functions.
        let (start, end, o) = unsafe {
            (
                read_points(t0, "t0")?,
                read_points(t1, "t1")?,
                io::descriptor(options, "options")?,
            )
        };
        io::check_pointer(hit.cast_const(), "hit")?;
        io::check_pointer(toi.cast_const(), "toi")?;
        let options = CcdOptions {
            min_separation: o.min_separation,
            tolerance: o.tolerance,
            max_iterations: o.max_iterations,
            t_max: o.t_max,
        };
        options.validate()?;
        let result = narrow(start, end, &options);
        // SAFETY: both checked non-NULL and aligned; writable per the contract.
        unsafe {
            hit.write(c_int::from(result.hit));
            toi.write(result.toi);
        }
        Ok(())
    })
}

/// Vertex-face CCD for linear motion over `[0, t_max]`. `t0` holds p, f0, f1, f2 (xyz
/// doubles) at the start, `t1` at the end. Conservative: `*hit = 0` proves no contact closer
/// than `min_separation`; `*hit = 1` may be a false positive within tolerance plus minimum
/// separation, and `*toi` is never later than the true earliest contact (`INFINITY` without
/// a hit). Errors: NULL pointers, too-small `struct_size`, NaN/Inf coordinates or options,
/// negative `min_separation`, non-positive `tolerance`, `t_max` outside (0, 1].
///
/// # Safety
/// `t0` and `t1` must point to 12 doubles; `options` to a `dm_ccd_options`; `hit` and `toi` to
/// writable values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_ccd_vertex_face(
    t0: *const f64,
    t1: *const f64,
    options: *const dm_ccd_options,
    hit: *mut c_int,
    toi: *mut f64,
) -> dm_status {
    // SAFETY: forwarded contract of this function.
    unsafe { query(t0, t1, options, hit, toi, vertex_face_ccd) }
}

/// Edge-edge CCD for linear motion over `[0, t_max]`. `t0` holds ea0, ea1, eb0, eb1 (xyz
/// doubles) at the start, `t1` at the end. Same guarantees and errors as `dm_ccd_vertex_face`.
///
/// # Safety
/// `t0` and `t1` must point to 12 doubles; `options` to a `dm_ccd_options`; `hit` and `toi` to
/// writable values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_ccd_edge_edge(
    t0: *const f64,
    t1: *const f64,
    options: *const dm_ccd_options,
    hit: *mut c_int,
    toi: *mut f64,
) -> dm_status {
    // SAFETY: forwarded contract of this function.
    unsafe { query(t0, t1, options, hit, toi, edge_edge_ccd) }
}
