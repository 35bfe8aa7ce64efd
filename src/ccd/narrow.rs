//! Narrow phase: conservative vertex-face and edge-edge CCD for linear motion over `[0, t_max]`,
//! written from the mathematics of Tight-Inclusion (Wang et al. 2021) with the corrected
//! numerical filter `max(|x|, 1)^3`.
//!
//! The query is answered in three steps, each in its own submodule:
//!
//! 1. [`prefilter`]: cheap conservative tests that prove a pair separated before any search
//!    (swept boxes for vertex-face, the Bernstein sign of the coplanarity cubic at zero
//!    minimum separation).
//! 2. [`inclusion`]: the exact range of the multilinear `F(t, u, v)` over a parameter box from
//!    its 8 corners, widened by the numerical filter of [`filter`].
//! 3. [`search`]: bisection of `[0, 1]^3` down to a box that may hold a root and is small
//!    enough, or until every box is excluded. The default visits boxes earliest `t` first;
//!    Tight-Inclusion's breadth-first order is kept as [`SearchOrder::BreadthFirst`]. Both give
//!    the same hit/miss answer when the iteration cap is not reached.
//!
//! Guarantee: `hit == false` proves there is no contact (distance at most `min_separation`
//! per axis) in `[0, t_max]`; `toi` is never later than the earliest contact. A hit may be a
//! false positive only when the elements come within about `tolerance + min_separation` plus
//! the filter, or when `max_iterations` cut the search short (`output_tolerance` says so).
//!
//! Units: `min_separation` and `tolerance` are absolute distances, in the units of the
//! coordinates (a tolerance of 1e-6 is 10 nm for a character in cm, 1 µm in m). The filter is
//! tuned to coordinates of magnitude about 1; for other scales use
//! [`vertex_face_ccd_scale_invariant`] / [`edge_edge_ccd_scale_invariant`] ([`scale`]),
//! which scale the query by a power of two (exactly) so the answer no longer depends on the
//! unit, only on the geometry and the absolute distances.

use glam::DVec3;

use crate::error::{Error, Result};

pub mod filter;
pub mod inclusion;
pub mod prefilter;
pub mod primitive;
pub mod scale;
pub mod search;

pub use prefilter::Prefilters;
pub use primitive::Primitive;
pub use scale::{edge_edge_ccd_scale_invariant, vertex_face_ccd_scale_invariant};
pub use search::SearchOrder;

/// Options of one CCD query. Distances are in the units of the coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CcdOptions {
    /// Minimum separation: distances up to this (per axis, an L-infinity box) count as contact.
    /// Default 0.
    pub min_separation: f64,
    /// Target co-domain width δ of the root finder. Default 1e-6.
    pub tolerance: f64,
    /// Cap on boxes examined; when reached the query reports a hit at a lower bound of the
    /// time of impact (conservative). 0 = unlimited. Default 1,000,000.
    pub max_iterations: u64,
    /// End of the time interval examined, in (0, 1]. Default 1.
    pub t_max: f64,
}

impl Default for CcdOptions {
    fn default() -> Self {
        Self {
            min_separation: 0.0,
            tolerance: 1e-6,
            max_iterations: 1_000_000,
            t_max: 1.0,
        }
    }
}

impl CcdOptions {
    /// Checks the options: finite, `min_separation >= 0`, `tolerance > 0`, `0 < t_max <= 1`.
    pub fn validate(&self) -> Result<()> {
        if !(self.min_separation.is_finite()
            && self.tolerance.is_finite()
            && self.t_max.is_finite())
        {
            return Err(Error::non_finite(format!(
                "CCD options are not finite: {self:?}"
            )));
        }
        if self.min_separation < 0.0 {
            return Err(Error::invalid(format!(
                "min_separation = {} is negative",
                self.min_separation
            )));
        }
        if self.tolerance <= 0.0 {
            return Err(Error::invalid(format!(
                "tolerance = {} is not positive",
                self.tolerance
            )));
        }
        if !(self.t_max > 0.0 && self.t_max <= 1.0) {
            return Err(Error::invalid(format!(
                "t_max = {} is not in (0, 1]",
                self.t_max
            )));
        }
        Ok(())
    }
}

/// The answer of one CCD query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CcdResult {
    /// Whether a contact (within tolerance and minimum separation) may happen in `[0, t_max]`.
    /// `false` is a proof that none happens.
    pub hit: bool,
    /// Time of impact, never later than the true earliest contact; `f64::INFINITY` without a hit.
    pub toi: f64,
    /// Co-domain precision reached (larger than the tolerance when the iteration cap cut the
    /// search short); 0 for a miss.
    pub output_tolerance: f64,
}

/// How a query is answered: which pre-filters run and in which order the search visits
/// boxes. Every method is conservative; they differ in speed, false positives and how close
/// the time of impact is to the true one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Method {
    /// Tests that may prove the pair separated before the search.
    pub prefilters: Prefilters,
    /// Box order of the root finder.
    pub order: SearchOrder,
}

impl Method {
    /// Plain Tight-Inclusion: no pre-filter, breadth-first search.
    pub const TIGHT_INCLUSION: Self = Self {
        prefilters: Prefilters::NONE,
        order: SearchOrder::BreadthFirst,
    };

    /// The default of [`vertex_face_ccd`] and [`edge_edge_ccd`]: every pre-filter and the
    /// earliest-first search.
    pub const DEFAULT: Self = Self {
        prefilters: Prefilters::ALL,
        order: SearchOrder::EarliestFirst,
    };
}

impl Default for Method {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl CcdResult {
    /// The answer "no contact in `[0, t_max]`" (`toi` infinite, `output_tolerance` 0).
    pub const MISS: Self = Self {
        hit: false,
        toi: f64::INFINITY,
        output_tolerance: 0.0,
    };

    /// A possible contact at time `toi`, found with co-domain precision `output_tolerance`.
    pub fn hit_at(toi: f64, output_tolerance: f64) -> Self {
        Self {
            hit: true,
            toi,
            output_tolerance,
        }
    }
}

/// Vertex-face CCD: point `p` against triangle `(f0, f1, f2)`; `start = [p, f0, f1, f2]` at
/// t = 0 and `end` at t = 1. Inputs must be finite and options valid (a non-finite input
/// gives a conservative hit at t = 0).
pub fn vertex_face_ccd(start: [DVec3; 4], end: [DVec3; 4], options: &CcdOptions) -> CcdResult {
    ccd(Primitive::VertexFace, start, end, options, Method::DEFAULT)
}

/// Edge-edge CCD: edge `(a0, a1)` against edge `(b0, b1)`; `start = [a0, a1, b0, b1]` at
/// t = 0 and `end` at t = 1. Inputs must be finite and options valid (a non-finite input
/// gives a conservative hit at t = 0).
pub fn edge_edge_ccd(start: [DVec3; 4], end: [DVec3; 4], options: &CcdOptions) -> CcdResult {
    ccd(Primitive::EdgeEdge, start, end, options, Method::DEFAULT)
}

/// CCD of either primitive with a choice of [`Method`] (for measuring what each part saves;
/// the answer is conservative with any choice). Points are ordered as in [`vertex_face_ccd`] and
/// [`edge_edge_ccd`].
pub fn ccd(
    primitive: Primitive,
    start: [DVec3; 4],
    end: [DVec3; 4],
    options: &CcdOptions,
    method: Method,
) -> CcdResult {
    if !start.iter().chain(&end).all(|p| p.is_finite()) {
        return CcdResult::hit_at(0.0, f64::INFINITY);
    }
    let prefilters = method.prefilters;
    if prefilters.separates(primitive, &start, &end, options.min_separation) {
        return CcdResult::MISS;
    }
    search::find_root(primitive, &start, &end, options, method.order)
}
