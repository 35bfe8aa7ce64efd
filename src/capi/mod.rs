//! The C API (v1): the only module of the crate with `unsafe` code.
//!
//! Conventions (DESIGN section 4; rustls-ffi and Embree are the models):
//! - prefix `dm_`; `dm_deformer` is opaque; functions are `dm_<object>_<verb>`;
//! - every fallible function returns a [`status::dm_status`] and writes its out-parameters only on
//!   success (the two-call size queries are the documented exception: they also report the
//!   size needed when the buffer is too small);
//! - every descriptor starts with `struct_size` and has a `*_default()` filler;
//! - every pointer is checked, every float is checked for NaN/Inf, every index for range;
//! - no panic crosses the boundary: each entry point runs inside [`guard::call`];
//! - thread safety: distinct deformers may be used concurrently, one deformer by one thread
//!   at a time; the `dm_last_error_message` buffer is thread-local.
#![allow(unsafe_code)]
#![allow(non_camel_case_types)]

pub mod ccd;
pub mod deformer;
pub mod guard;
pub mod io;
pub mod status;
pub mod types;
pub mod version;
