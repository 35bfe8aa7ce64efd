//! The boundary guard: catches panics, turns errors into statuses and keeps the thread-local
//! last error message (`dm_last_error_message`).

use std::cell::RefCell;
use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::status::dm_status;

/// An error at the boundary: a status and a message naming the argument.
#[derive(Debug)]
pub struct FfiError {
    /// The status the C caller receives.
    pub status: dm_status,
    /// The message `dm_last_error_message` returns.
    pub message: String,
}

impl FfiError {
    /// An error with `status` and `message`.
    pub fn new(status: dm_status, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }

    /// A NULL pointer passed as `argument`.
    pub fn null(argument: &str) -> Self {
        Self::new(
            dm_status::DM_STATUS_NULL_POINTER,
            format!("{argument} is NULL"),
        )
    }
}

impl From<crate::error::Error> for FfiError {
    fn from(error: crate::error::Error) -> Self {
        Self::new(error.kind.into(), error.message)
    }
}

/// What an entry point body returns.
pub type FfiResult = Result<(), FfiError>;

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

fn set_last_error(message: &str) {
    LAST_ERROR.with(|last| {
        let mut last = last.borrow_mut();
        last.clear();
        last.push_str(message);
    });
}

/// Runs an entry point body: a panic becomes `DM_STATUS_INTERNAL`, an error its status; the
/// thread's last error message is set on failure and cleared on success.
pub fn call(body: impl FnOnce() -> FfiResult) -> dm_status {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {
            set_last_error("");
            dm_status::DM_STATUS_OK
        }
        Ok(Err(error)) => {
            set_last_error(&error.message);
            error.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            set_last_error(&format!("internal error (please report): {what}"));
            dm_status::DM_STATUS_INTERNAL
        }
    }
}

/// Copies the calling thread's last error message (empty after a successful call) into
/// `buf`, truncated to `capacity - 1` bytes and NUL-terminated, and returns its full length
/// in bytes (without the NUL). With `buf` NULL or `capacity` 0 nothing is written: call it
/// that way to size a buffer. Thread-safe: each thread has its own message.
///
/// # Safety
/// `buf` must be NULL or point to `capacity` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dm_last_error_message(buf: *mut c_char, capacity: usize) -> usize {
    let copy = |message: &String| {
        let bytes = message.as_bytes();
        if !buf.is_null() && capacity > 0 {
            let n = bytes.len().min(capacity - 1);
            // SAFETY: the caller guarantees `buf` has `capacity` writable bytes and
            // n + 1 <= capacity; the source is a live String that cannot overlap it.
            unsafe {
                std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf.cast::<u8>(), n);
                *buf.add(n) = 0;
            }
        }
        bytes.len()
    };
    catch_unwind(AssertUnwindSafe(|| {
        LAST_ERROR.with(|last| copy(&last.borrow()))
    }))
    .unwrap_or(0)
}
