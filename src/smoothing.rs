//! Laplacian smoothing as a precomputed sparse operator (CSR), applied without allocating.
//!
//! One iteration moves every vertex towards the weighted average of its neighbours along the
//! polygon edges of the welded mesh: `p' = p + a_i (Σ_j w_ij p_j − p)`, with each row's
//! weights `w_ij` normalised to sum 1 and `a_i = step · mask_i` (0 for pinned boundary
//! vertices and for vertices without neighbours). The weights are non-negative, so each
//! step is a convex combination and stays stable for any step in [0, 1].

use glam::{DVec3, Vec3A};

use crate::error::{Error, Result};
use crate::parallel::for_each_chunk;
use crate::settings::{SmoothingSettings, SmoothingWeights};
use crate::topology::Topology;

/// Upper bound on a cotangent (an angle of about 5.7°): slivers cannot let one edge dominate.
pub const COTANGENT_CAP: f64 = 10.0;

/// A row sum below this counts as zero: the row falls back to uniform weights.
const ZERO_ROW_SUM: f64 = 1e-12;

/// The smoothing operator of one welded mesh and one set of smoothing settings.
#[derive(Clone, Debug, Default)]
pub struct SmoothingOperator {
    offsets: Vec<u32>,
    columns: Vec<u32>,
    weights: Vec<f32>,
    steps: Vec<f32>,
    uniform: bool,
}

impl SmoothingOperator {
    /// Builds the operator over the edges of `topology` from its rest positions. Fails when
    /// the step is not in [0, 1] or the mask has the wrong length or non-finite values
    /// (mask values are clamped to [0, 1] and averaged over welded duplicates).
    pub fn new(topology: &Topology, settings: &SmoothingSettings) -> Result<Self> {
        let steps = vertex_steps(topology, settings)?;
        let raw = match settings.weights {
            SmoothingWeights::Uniform => vec![1.0; topology.neighbor_indices.len()],
            SmoothingWeights::Cotangent => cotangent_weights(topology),
            SmoothingWeights::EdgeLength => edge_length_weights(topology),
        };
        Ok(Self {
            offsets: topology.neighbor_offsets.clone(),
            columns: topology.neighbor_indices.clone(),
            weights: normalise_rows(&topology.neighbor_offsets, raw),
            steps,
            uniform: settings.weights == SmoothingWeights::Uniform,
        })
    }

    /// Number of vertices (rows).
    pub fn vertex_count(&self) -> usize {
        self.steps.len()
    }

    /// Neighbours of vertex `v` and their normalised weights.
    pub fn row(&self, v: usize) -> (&[u32], &[f32]) {
        let range = self.offsets[v] as usize..self.offsets[v + 1] as usize;
        (&self.columns[range.clone()], &self.weights[range])
    }

    /// The effective step `a_i` of vertex `v` (0 = the vertex does not move).
    pub fn step(&self, v: usize) -> f32 {
        self.steps[v]
    }

    /// Runs `iterations` iterations from `input`, leaving the result in `out`; `scratch` is
    /// the second ping-pong buffer. All three have one entry per vertex. Zero iterations
    /// copies `input`. Splits the rows over the current rayon pool when `parallel` is set.
    pub fn smooth(
        &self,
        input: &[Vec3A],
        out: &mut [Vec3A],
        scratch: &mut [Vec3A],
        iterations: u32,
        parallel: bool,
    ) {
        debug_assert!(input.len() == self.vertex_count() && out.len() == input.len());
        if iterations == 0 {
            out.copy_from_slice(input);
            return;
        }
        // Start on the buffer that makes the last iteration land in `out`.
        let (mut dst, mut other) = if iterations % 2 == 1 {
            (out, scratch)
        } else {
            (scratch, out)
        };
        self.iterate(input, dst, parallel);
        for _ in 1..iterations {
            std::mem::swap(&mut dst, &mut other);
            self.iterate(other, dst, parallel);
        }
    }

    /// One iteration from `src` into `dst`.
    pub fn iterate(&self, src: &[Vec3A], dst: &mut [Vec3A], parallel: bool) {
        let uniform = self.uniform;
        for_each_chunk(parallel, dst, |first, chunk| {
            if uniform {
                self.iterate_rows::<true>(src, first, chunk)
            } else {
                self.iterate_rows::<false>(src, first, chunk)
            }
        });
    }

    /// One iteration of rows `first..first + dst.len()`; `UNIFORM` skips reading the weights
    /// (all equal to 1 / row length).
    fn iterate_rows<const UNIFORM: bool>(&self, src: &[Vec3A], first: usize, dst: &mut [Vec3A]) {
        let rows = first..first + dst.len();
        let offsets = self.offsets[first..=rows.end].windows(2);
        let here = src[rows.clone()].iter();
        for (((d, &p), &a), span) in dst.iter_mut().zip(here).zip(&self.steps[rows]).zip(offsets) {
            let range = span[0] as usize..span[1] as usize;
            let weights: &[f32] = if UNIFORM {
                &[]
            } else {
                &self.weights[range.clone()]
            };
            let average = row_average::<UNIFORM>(src, &self.columns[range], weights);
            *d = p + a * (average - p);
        }
    }
}

/// The weighted average of `src` over one row's `columns` (the plain mean when `UNIFORM`, in
/// which case `weights` is not read; zero for an empty row). The rows of triangle, quad and
/// triangulated quad meshes (3 to 8 neighbours) take a loop of fixed length, unrolled: the
/// same sums in the same order, without a loop whose length changes from one row to the
/// next (at 53k vertices a uniform iteration took about 0.75 times as long, a cotangent one
/// about 0.95).
#[inline(always)]
fn row_average<const UNIFORM: bool>(src: &[Vec3A], columns: &[u32], weights: &[f32]) -> Vec3A {
    match columns.len() {
        3 => fixed_row_average::<UNIFORM, 3>(src, columns, weights),
        4 => fixed_row_average::<UNIFORM, 4>(src, columns, weights),
        5 => fixed_row_average::<UNIFORM, 5>(src, columns, weights),
        6 => fixed_row_average::<UNIFORM, 6>(src, columns, weights),
        7 => fixed_row_average::<UNIFORM, 7>(src, columns, weights),
        8 => fixed_row_average::<UNIFORM, 8>(src, columns, weights),
        n if UNIFORM => neighbour_sum(src, columns) * (1.0 / n.max(1) as f32),
        _ => weighted_sum(src, columns, weights),
    }
}

/// [`row_average`] of a row of exactly `N` neighbours.
#[inline(always)]
fn fixed_row_average<const UNIFORM: bool, const N: usize>(
    src: &[Vec3A],
    columns: &[u32],
    weights: &[f32],
) -> Vec3A {
    let columns: &[u32; N] = columns
        .try_into()
        .expect("a row of as many neighbours as the match chose");
    if UNIFORM {
        neighbour_sum(src, columns) * (1.0 / N as f32)
    } else {
        let weights: &[f32; N] = weights.try_into().expect("a weight per neighbour");
        weighted_sum(src, columns, weights)
    }
}

/// `Σ src[c_j]` over `columns`, in order.
#[inline(always)]
fn neighbour_sum(src: &[Vec3A], columns: &[u32]) -> Vec3A {
    columns
        .iter()
        .fold(Vec3A::ZERO, |s, &c| s + src[c as usize])
}

/// `Σ w_j src[c_j]` over `columns` and `weights`, in order.
#[inline(always)]
fn weighted_sum(src: &[Vec3A], columns: &[u32], weights: &[f32]) -> Vec3A {
    columns
        .iter()
        .zip(weights)
        .fold(Vec3A::ZERO, |s, (&c, &w)| s + w * src[c as usize])
}

/// `step * mask_i` per welded vertex, 0 where pinned or without neighbours.
fn vertex_steps(topology: &Topology, settings: &SmoothingSettings) -> Result<Vec<f32>> {
    if !settings.step.is_finite() {
        return Err(Error::non_finite(format!(
            "smoothing step {} is not finite",
            settings.step
        )));
    }
    if !(0.0..=1.0).contains(&settings.step) {
        return Err(Error::invalid(format!(
            "smoothing step {} is not in [0, 1]",
            settings.step
        )));
    }
    let mut steps = match &settings.mask {
        None => vec![1.0; topology.vertex_count()],
        Some(mask) => welded_mask(topology, mask)?,
    };
    let pinned = settings
        .pin_boundaries
        .then(|| topology.boundary_vertex_mask());
    for (v, s) in steps.iter_mut().enumerate() {
        let fixed =
            topology.neighbors(v as u32).is_empty() || pinned.as_ref().is_some_and(|p| p[v]);
        *s = if fixed { 0.0 } else { *s * settings.step };
    }
    Ok(steps)
}

/// A per input vertex mask, clamped to [0, 1] and averaged over each welded vertex's inputs.
pub fn welded_mask(topology: &Topology, mask: &[f32]) -> Result<Vec<f32>> {
    if mask.len() != topology.weld_map.len() {
        return Err(Error::count_mismatch(format!(
            "mask has {} values for {} input vertices",
            mask.len(),
            topology.weld_map.len()
        )));
    }
    if let Some(i) = mask.iter().position(|m| !m.is_finite()) {
        return Err(Error::non_finite(format!(
            "mask[{i}] = {} is not finite",
            mask[i]
        )));
    }
    let n = topology.vertex_count();
    let (mut sum, mut count) = (vec![0.0f32; n], vec![0u32; n]);
    for (&w, &m) in topology.weld_map.iter().zip(mask) {
        sum[w as usize] += m.clamp(0.0, 1.0);
        count[w as usize] += 1;
    }
    Ok(sum
        .iter()
        .zip(&count)
        .map(|(&s, &c)| s / c.max(1) as f32)
        .collect())
}

/// Divides each row by its sum; rows summing to (nearly) zero become uniform.
fn normalise_rows(offsets: &[u32], raw: Vec<f64>) -> Vec<f32> {
    let mut out = vec![0.0f32; raw.len()];
    for span in offsets.windows(2) {
        let range = span[0] as usize..span[1] as usize;
        let sum: f64 = raw[range.clone()].iter().sum();
        let uniform = 1.0 / range.len().max(1) as f64;
        for (o, &w) in out[range.clone()].iter_mut().zip(&raw[range]) {
            *o = if sum > ZERO_ROW_SUM {
                (w / sum) as f32
            } else {
                uniform as f32
            };
        }
    }
    out
}

/// The CSR entry of neighbour `b` in row `a`, if `a`-`b` is an edge.
fn entry(topology: &Topology, a: u32, b: u32) -> Option<usize> {
    let start = topology.neighbor_offsets[a as usize] as usize;
    topology
        .neighbors(a)
        .binary_search(&b)
        .ok()
        .map(|k| start + k)
}

/// Clamped cotangent weights of the rest triangulation: each triangle adds half the
/// cotangent of each corner to the opposite edge, when that edge is a polygon edge
/// (fan diagonals inside polygons are not smoothing edges).
fn cotangent_weights(topology: &Topology) -> Vec<f64> {
    let mut w = vec![0.0f64; topology.neighbor_indices.len()];
    let p = |v: u32| -> DVec3 { topology.positions[v as usize].as_dvec3() };
    for tri in &topology.triangles {
        for k in 0..3 {
            let (a, b, c) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
            let (u, v) = (p(a) - p(c), p(b) - p(c));
            let area2 = u.cross(v).length();
            if area2 <= 0.0 {
                continue;
            }
            let cot = (u.dot(v) / area2).clamp(0.0, COTANGENT_CAP);
            if let (Some(ab), Some(ba)) = (entry(topology, a, b), entry(topology, b, a)) {
                w[ab] += 0.5 * cot;
                w[ba] += 0.5 * cot;
            }
        }
    }
    w
}

/// Rest edge lengths as weights.
fn edge_length_weights(topology: &Topology) -> Vec<f64> {
    let mut w = Vec::with_capacity(topology.neighbor_indices.len());
    for v in 0..topology.vertex_count() {
        let here = topology.positions[v].as_dvec3();
        for &n in topology.neighbors(v as u32) {
            w.push(here.distance(topology.positions[n as usize].as_dvec3()));
        }
    }
    w
}

#[cfg(test)]
mod tests;
