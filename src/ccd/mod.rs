//! Continuous collision detection for linearly moving points, edges and triangles.
//!
//! - [`narrow`]: conservative vertex-face and edge-edge CCD (Tight-Inclusion, from its
//!   mathematics): never misses a contact, returns a time of impact never later than the true one.
//! - [`broad`]: swept-box broad phase on the box tree, built and traversed in parallel.
//! - [`diagonal`]: extents along the six face diagonals, the broad phase's second test
//!   (tighter than boxes around diagonal motion).
//! - [`box_tree`]: a Morton-ordered 4-wide box tree for every overlapping pair of boxes
//!   that move every frame (the static mode and the static self-intersection check).
//! - [`morton`]: Morton codes of points and the radix sort by them (the box tree's order).
//! - [`occupancy`]: a coarse bit grid of boxes, to keep only what may meet a focus region.
//! - [`focused`]: the sweep's broad phase: sorted candidates of a focus region, from one
//!   swept box per vertex.
//! - [`radix`]: a radix sort of integer keys gathered in chunks.
//! - [`split_order`]: recursive median splits at powers of two, the box tree's order when it
//!   is laid out once (the static self-intersection checker).
//! - [`focus`]: the split of a search restricted to a focus region (flagged items and the
//!   others that may meet them).
//!
//! [`narrow`]: crate::ccd::narrow
//! [`broad`]: crate::ccd::broad
//! [`diagonal`]: crate::ccd::diagonal
//! [`box_tree`]: crate::ccd::box_tree
//! [`morton`]: crate::ccd::morton
//! [`occupancy`]: crate::ccd::occupancy
//! [`focused`]: crate::ccd::focused
//! [`radix`]: crate::ccd::radix
//! [`split_order`]: crate::ccd::split_order
//! [`focus`]: crate::ccd::focus

pub mod box_tree;
pub mod broad;
pub mod diagonal;
pub mod focus;
pub mod focused;
pub mod laid_out;
pub mod morton;
pub mod narrow;
pub mod occupancy;
pub mod radix;
pub mod split_order;
