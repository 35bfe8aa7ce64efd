//! The C API (v1). All `unsafe` code of the crate lives in this module.
#![allow(unsafe_code)]
