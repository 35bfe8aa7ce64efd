//! Library version: the `DM_VERSION_*` macros and `dm_version()`.

/// Major version of the C ABI: changes only with incompatible changes.
pub const DM_VERSION_MAJOR: u32 = 1;
/// Minor version: functions, statuses and appended struct fields added compatibly.
pub const DM_VERSION_MINOR: u32 = 1;
/// Patch version: fixes only.
pub const DM_VERSION_PATCH: u32 = 0;

/// The version packed as `(major << 16) | (minor << 8) | patch`; equals
/// `DM_VERSION_MAJOR`, `DM_VERSION_MINOR`, `DM_VERSION_PATCH` of the header the caller was
/// compiled against when the library matches it. Thread-safe; never fails.
#[unsafe(no_mangle)]
pub extern "C" fn dm_version() -> u32 {
    (DM_VERSION_MAJOR << 16) | (DM_VERSION_MINOR << 8) | DM_VERSION_PATCH
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_constants_match_the_crate_version() {
        let parse = |s: &str| s.parse::<u32>().unwrap();
        assert_eq!(DM_VERSION_MAJOR, parse(env!("CARGO_PKG_VERSION_MAJOR")));
        assert_eq!(DM_VERSION_MINOR, parse(env!("CARGO_PKG_VERSION_MINOR")));
        assert_eq!(DM_VERSION_PATCH, parse(env!("CARGO_PKG_VERSION_PATCH")));
        assert_eq!(dm_version() >> 16, DM_VERSION_MAJOR);
    }
}
