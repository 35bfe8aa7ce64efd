//! Errors returned by the library. Each kind maps to its own C status (see [`crate::capi`]).

use std::fmt;

/// The kind of a failure: what the caller did wrong (or what went wrong inside).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// An argument is outside its documented domain (negative tolerance, zero stride, ...).
    InvalidArgument,
    /// A number is NaN or infinite.
    NonFinite,
    /// An index (vertex, bone, face corner) is out of range.
    IndexOutOfRange,
    /// Two counts that must agree do not (buffer lengths, face sizes versus indices).
    CountMismatch,
    /// The number of bone matrices given differs from the skin's bone count.
    BoneCountMismatch,
    /// The operation needs a skin and none was set.
    NoSkin,
    /// The operation needs a bound deformer (`bind` first).
    NotBound,
    /// A caller's buffer is too small for the result.
    BufferTooSmall,
    /// An input file or stream could not be read or is malformed.
    Io,
    /// A bug or an unexpected state inside the library.
    Internal,
}

/// An error with its kind and a human-readable message naming the offending input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    /// What went wrong, for programmatic handling.
    pub kind: ErrorKind,
    /// What went wrong, for people: names the argument and the value.
    pub message: String,
}

impl Error {
    /// Makes an error of `kind` with `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// An [`ErrorKind::InvalidArgument`] error.
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::InvalidArgument, message)
    }

    /// An [`ErrorKind::NonFinite`] error.
    pub fn non_finite(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::NonFinite, message)
    }

    /// An [`ErrorKind::IndexOutOfRange`] error.
    pub fn out_of_range(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::IndexOutOfRange, message)
    }

    /// An [`ErrorKind::CountMismatch`] error.
    pub fn count_mismatch(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::CountMismatch, message)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Fails with [`ErrorKind::NonFinite`] if any component of any point is NaN or infinite.
/// `what` names the buffer in the message.
pub fn check_finite_points(points: &[glam::Vec3], what: &str) -> Result<()> {
    match points.iter().position(|p| !p.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::non_finite(format!(
            "{what}[{i}] = {:?} is not finite",
            points[i]
        ))),
    }
}
