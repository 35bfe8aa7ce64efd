//! Continuous collision detection for linearly moving points, edges and triangles.
//!
//! - [`narrow`]: conservative vertex-face and edge-edge CCD (Tight-Inclusion, from its
//!   mathematics): never misses a contact, returns a time of impact never later than the true one.
//! - [`broad`]: swept-box broad phase (BVH) built and queried in parallel.

pub mod box_tree;
pub mod broad;
pub mod narrow;
pub mod occupancy;
