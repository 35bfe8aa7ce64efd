//! Checked access to the caller's memory: NULL and alignment checks, strided position
//! buffers, `struct_size` checks. Every raw read and write of the C API goes through here.

use glam::{Mat4, Vec3};

use super::guard::FfiError;
use super::status::dm_status;

/// Bytes between consecutive positions: `stride`, or 12 (packed) when `stride` is 0.
/// Fails unless the stride holds 3 floats and keeps them 4-byte aligned.
pub fn position_stride(stride: u32, argument: &str) -> Result<usize, FfiError> {
    let stride = if stride == 0 { 12 } else { stride as usize };
    if stride < 12 || stride % 4 != 0 {
        return Err(FfiError::new(
            dm_status::DM_STATUS_INVALID_ARGUMENT,
            format!(
                "{argument} = {stride} bytes: must be 0 (packed) or a multiple of 4 that is at least 12"
            ),
        ));
    }
    Ok(stride)
}

/// Fails with `DM_STATUS_NULL_POINTER` or `DM_STATUS_INVALID_ARGUMENT` (misaligned) for `ptr`.
pub fn check_pointer<T>(ptr: *const T, argument: &str) -> Result<(), FfiError> {
    if ptr.is_null() {
        return Err(FfiError::null(argument));
    }
    if !(ptr as usize).is_multiple_of(align_of::<T>()) {
        return Err(FfiError::new(
            dm_status::DM_STATUS_INVALID_ARGUMENT,
            format!("{argument} is not aligned to {} bytes", align_of::<T>()),
        ));
    }
    Ok(())
}

/// Borrows `len` elements at `ptr` (checked for NULL and alignment; an empty slice may be NULL).
///
/// # Safety
/// When non-NULL, `ptr` must point to `len` initialised `T` that stay valid and unmodified
/// for the returned lifetime.
pub unsafe fn slice<'a, T>(ptr: *const T, len: usize, argument: &str) -> Result<&'a [T], FfiError> {
    if len == 0 {
        return Ok(&[]);
    }
    check_pointer(ptr, argument)?;
    // SAFETY: non-NULL and aligned (checked above); the caller guarantees `len` valid elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// Mutably borrows `len` elements at `ptr` (checked; an empty slice may be NULL).
///
/// # Safety
/// When non-NULL, `ptr` must point to `len` writable `T`, not aliased during the borrow.
pub unsafe fn slice_mut<'a, T>(
    ptr: *mut T,
    len: usize,
    argument: &str,
) -> Result<&'a mut [T], FfiError> {
    if len == 0 {
        return Ok(&mut []);
    }
    check_pointer(ptr.cast_const(), argument)?;
    // SAFETY: non-NULL and aligned (checked above); the caller guarantees `len` writable,
    // unaliased elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// Reads `count` strided float triples into `out` (cleared first, capacity reused).
///
/// # Safety
/// `ptr` must point to `count` records of `stride` bytes (the last may end after its third
/// float), each starting with three floats.
pub unsafe fn read_positions(
    ptr: *const f32,
    stride: u32,
    count: usize,
    out: &mut Vec<Vec3>,
    argument: &str,
) -> Result<(), FfiError> {
    out.clear();
    if count == 0 {
        return Ok(());
    }
    check_pointer(ptr, argument)?;
    let stride = position_stride(stride, argument)?;
    out.reserve(count);
    let base = ptr.cast::<u8>();
    for i in 0..count {
        // SAFETY: record i lies within the caller's buffer (contract above); the pointer is
        // 4-byte aligned because `ptr` is and the stride is a multiple of 4.
        let p = unsafe { &*base.add(i * stride).cast::<[f32; 3]>() };
        out.push(Vec3::from_array(*p));
    }
    crate::error::check_finite_points(out, argument).map_err(FfiError::from)
}

/// Writes `points` to the strided buffer at `ptr`.
///
/// # Safety
/// `ptr` must point to `points.len()` writable records of `stride` bytes (the last may end
/// after its third float), not aliased by any other argument.
pub unsafe fn write_positions(
    ptr: *mut f32,
    stride: u32,
    points: &[Vec3],
    argument: &str,
) -> Result<(), FfiError> {
    if points.is_empty() {
        return Ok(());
    }
    check_pointer(ptr.cast_const(), argument)?;
    let stride = position_stride(stride, argument)?;
    let base = ptr.cast::<u8>();
    for (i, p) in points.iter().enumerate() {
        // SAFETY: record i lies within the caller's writable buffer (contract above) and is
        // 4-byte aligned (aligned base, stride a multiple of 4).
        unsafe { *base.add(i * stride).cast::<[f32; 3]>() = p.to_array() };
    }
    Ok(())
}

/// Reads `count` column-major 4x4 float matrices into `out` (cleared first, capacity reused),
/// failing on NaN or infinity.
///
/// # Safety
/// `ptr` must point to `16 * count` floats.
pub unsafe fn read_matrices(
    ptr: *const f32,
    count: usize,
    out: &mut Vec<Mat4>,
    argument: &str,
) -> Result<(), FfiError> {
    out.clear();
    // SAFETY: forwarded contract: 16 * count floats at `ptr`.
    let floats = unsafe { slice(ptr, 16 * count, argument)? };
    out.extend(floats.chunks_exact(16).map(Mat4::from_cols_slice));
    match out.iter().position(|m| !m.is_finite()) {
        None => Ok(()),
        Some(i) => Err(FfiError::new(
            dm_status::DM_STATUS_NON_FINITE,
            format!("{argument}: matrix {i} has a NaN or infinite element"),
        )),
    }
}

/// Borrows a descriptor after checking it is non-NULL and its `struct_size` (the first
/// field) is at least this version's size.
///
/// # Safety
/// `ptr` must be NULL or point to a readable `T` whose first field is a `u32` struct size
/// of at most the bytes actually readable.
pub unsafe fn descriptor<'a, T>(ptr: *const T, argument: &str) -> Result<&'a T, FfiError> {
    check_pointer(ptr, argument)?;
    // SAFETY: non-NULL and aligned; every descriptor is #[repr(C)] with `u32 struct_size` first.
    let size = unsafe { *ptr.cast::<u32>() } as usize;
    if size < size_of::<T>() {
        return Err(FfiError::new(
            dm_status::DM_STATUS_STRUCT_SIZE,
            format!(
                "{argument}->struct_size = {size}, expected at least {} (initialise it with its *_default() function)",
                size_of::<T>()
            ),
        ));
    }
    // SAFETY: the caller's struct is at least as large as T (checked) and T is plain data.
    Ok(unsafe { &*ptr })
}

/// Like [`descriptor`] for an output struct: checks NULL and `struct_size`, returns it writable.
///
/// # Safety
/// As [`descriptor`], and the struct must be writable and unaliased.
pub unsafe fn out_descriptor<'a, T>(ptr: *mut T, argument: &str) -> Result<&'a mut T, FfiError> {
    // SAFETY: forwarded contract.
    unsafe { descriptor(ptr.cast_const(), argument)? };
    // SAFETY: checked above; writable and unaliased per the contract.
    Ok(unsafe { &mut *ptr })
}

/// Writes `value` through an out-pointer.
///
/// # Safety
/// `ptr` must be NULL or point to a writable `T`.
pub unsafe fn write_out<T>(ptr: *mut T, value: T, argument: &str) -> Result<(), FfiError> {
    check_pointer(ptr.cast_const(), argument)?;
    // SAFETY: non-NULL and aligned (checked); writable per the contract.
    unsafe { ptr.write(value) };
    Ok(())
}

/// The two-call size query: writes the total to `count`; copies `items` to `out` when it has
/// room (`out` may be NULL to ask for the size only), else fails with
/// `DM_STATUS_BUFFER_TOO_SMALL` after writing what fits.
///
/// # Safety
/// `out` must be NULL or point to `capacity` writable `T`; `count` to a writable `size_t`.
pub unsafe fn write_list<T: Copy>(
    items: &[T],
    out: *mut T,
    capacity: usize,
    count: *mut usize,
    argument: &str,
) -> Result<(), FfiError> {
    check_pointer(count.cast_const(), "count")?;
    if !out.is_null() {
        // SAFETY: forwarded contract: `capacity` writable elements.
        let dst = unsafe { slice_mut(out, capacity.min(items.len()), argument)? };
        dst.copy_from_slice(&items[..dst.len()]);
    }
    // SAFETY: checked non-NULL and aligned above.
    unsafe { count.write(items.len()) };
    if !out.is_null() && capacity < items.len() {
        return Err(FfiError::new(
            dm_status::DM_STATUS_BUFFER_TOO_SMALL,
            format!(
                "{argument} holds {capacity} items, {} needed (written to count)",
                items.len()
            ),
        ));
    }
    Ok(())
}
