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

#[cfg(test)]
mod tests {
    /// Every name the header declares carries the library's prefix, so nothing of the Rust API
    /// leaks into C and nothing can clash with a host's names (lib.rs marks every other module
    /// `cbindgen:ignore`).
    #[test]
    fn header_names_are_prefixed() {
        let header =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/include/deltamush.h"))
                .expect("include/deltamush.h is checked in");
        let prefixed = |name: &str| {
            name.starts_with("dm_") || name.starts_with("DM_") || name.starts_with("DELTAMUSH_")
        };
        let mut names = Vec::new();
        for line in header.lines() {
            let words: Vec<&str> = line.split_whitespace().collect();
            match words.as_slice() {
                ["#define", name, ..] => names.push(name.to_string()),
                ["typedef", "struct", name, ..] | ["}", name] => {
                    names.push(name.trim_end_matches(';').to_string())
                }
                [_, ..] if line.ends_with(");") && !line.starts_with(' ') => {
                    let before_paren = line.split('(').next().unwrap_or("");
                    let name = before_paren.split_whitespace().last().unwrap_or("");
                    names.push(name.trim_start_matches('*').to_string());
                }
                _ => {}
            }
        }
        assert!(names.len() > 30, "parsed only {} names", names.len());
        let leaked: Vec<&String> = names.iter().filter(|n| !prefixed(n)).collect();
        assert!(
            leaked.is_empty(),
            "unprefixed names in the header: {leaked:?}"
        );
    }
}
