//! `dm_status`: the result of every fallible C function, and `dm_status_name`.

use std::ffi::c_char;

use crate::error::ErrorKind;

/// Result of every fallible `dm_` function. `DM_STATUS_OK` is 0; the type is 32 bits wide.
/// New statuses may be appended in later minor versions; treat unknown values as errors.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum dm_status {
    /// Success.
    DM_STATUS_OK = 0,
    /// A required pointer argument was NULL.
    DM_STATUS_NULL_POINTER = 1,
    /// A descriptor's `struct_size` is smaller than this version's struct.
    DM_STATUS_STRUCT_SIZE = 2,
    /// An argument is outside its documented domain (negative tolerance, bad stride, ...).
    DM_STATUS_INVALID_ARGUMENT = 3,
    /// A float argument (position, matrix, weight, option) is NaN or infinite.
    DM_STATUS_NON_FINITE = 4,
    /// An index (vertex, bone, face corner) is out of range.
    DM_STATUS_INDEX_OUT_OF_RANGE = 5,
    /// Counts that must agree do not.
    DM_STATUS_COUNT_MISMATCH = 6,
    /// The bone count passed to evaluate differs from the skin's.
    DM_STATUS_BONE_COUNT_MISMATCH = 7,
    /// The call needs a skin: call `dm_deformer_set_skin` first.
    DM_STATUS_NO_SKIN = 8,
    /// The call needs a bound deformer: call `dm_deformer_bind` first.
    DM_STATUS_NOT_BOUND = 9,
    /// The caller's buffer is too small; the count out-parameter holds the size needed.
    DM_STATUS_BUFFER_TOO_SMALL = 10,
    /// A file could not be read or is malformed.
    DM_STATUS_IO = 11,
    /// A bug inside the library (including a caught panic). Please report it.
    DM_STATUS_INTERNAL = 12,
}

impl From<ErrorKind> for dm_status {
    fn from(kind: ErrorKind) -> Self {
        match kind {
            ErrorKind::InvalidArgument => dm_status::DM_STATUS_INVALID_ARGUMENT,
            ErrorKind::NonFinite => dm_status::DM_STATUS_NON_FINITE,
            ErrorKind::IndexOutOfRange => dm_status::DM_STATUS_INDEX_OUT_OF_RANGE,
            ErrorKind::CountMismatch => dm_status::DM_STATUS_COUNT_MISMATCH,
            ErrorKind::BoneCountMismatch => dm_status::DM_STATUS_BONE_COUNT_MISMATCH,
            ErrorKind::NoSkin => dm_status::DM_STATUS_NO_SKIN,
            ErrorKind::NotBound => dm_status::DM_STATUS_NOT_BOUND,
            ErrorKind::BufferTooSmall => dm_status::DM_STATUS_BUFFER_TOO_SMALL,
            ErrorKind::Io => dm_status::DM_STATUS_IO,
            ErrorKind::Internal => dm_status::DM_STATUS_INTERNAL,
        }
    }
}

/// The NUL-terminated name of every status, indexed by its value.
const STATUS_NAMES: [&std::ffi::CStr; 13] = [
    c"DM_STATUS_OK",
    c"DM_STATUS_NULL_POINTER",
    c"DM_STATUS_STRUCT_SIZE",
    c"DM_STATUS_INVALID_ARGUMENT",
    c"DM_STATUS_NON_FINITE",
    c"DM_STATUS_INDEX_OUT_OF_RANGE",
    c"DM_STATUS_COUNT_MISMATCH",
    c"DM_STATUS_BONE_COUNT_MISMATCH",
    c"DM_STATUS_NO_SKIN",
    c"DM_STATUS_NOT_BOUND",
    c"DM_STATUS_BUFFER_TOO_SMALL",
    c"DM_STATUS_IO",
    c"DM_STATUS_INTERNAL",
];

/// Returns the name of a status as a static NUL-terminated string (`"DM_STATUS_OK"`, ...),
/// or `"DM_STATUS_UNKNOWN"` for a value that is not a status. Never NULL; never fails.
/// The argument is a plain 32-bit integer so that any value a caller passes is defined.
/// Thread-safe.
#[unsafe(no_mangle)]
pub extern "C" fn dm_status_name(status: i32) -> *const c_char {
    usize::try_from(status)
        .ok()
        .and_then(|i| STATUS_NAMES.get(i))
        .map_or(c"DM_STATUS_UNKNOWN".as_ptr(), |name| name.as_ptr())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_has_its_own_name() {
        let all = [
            dm_status::DM_STATUS_OK,
            dm_status::DM_STATUS_NULL_POINTER,
            dm_status::DM_STATUS_STRUCT_SIZE,
            dm_status::DM_STATUS_INVALID_ARGUMENT,
            dm_status::DM_STATUS_NON_FINITE,
            dm_status::DM_STATUS_INDEX_OUT_OF_RANGE,
            dm_status::DM_STATUS_COUNT_MISMATCH,
            dm_status::DM_STATUS_BONE_COUNT_MISMATCH,
            dm_status::DM_STATUS_NO_SKIN,
            dm_status::DM_STATUS_NOT_BOUND,
            dm_status::DM_STATUS_BUFFER_TOO_SMALL,
            dm_status::DM_STATUS_IO,
            dm_status::DM_STATUS_INTERNAL,
        ];
        assert_eq!(all.len(), STATUS_NAMES.len());
        for status in all {
            let name = STATUS_NAMES[status as usize].to_str().unwrap();
            assert_eq!(name, format!("{status:?}"));
        }
        assert_eq!(STATUS_NAMES[0].to_str().unwrap(), "DM_STATUS_OK");
    }
}
