//! Targets of the quality passes (the paper's section 4.3). The targets are only a goal: the
//! resolver moves towards both at once with one CCD-checked sweep (the tangential target
//! taken from the state the smoothed scales give), so no pass can create an intersection.
//!
//! - Delta-scale smoothing: lowers the scales next to frozen vertices towards their
//!   neighbours' so a frozen region fades out instead of creasing; scales never rise (a
//!   frozen vertex is not pushed back into its contact).
//! - Tangential smoothing: moves each vertex near a resolved region towards the average of
//!   its neighbours projected onto its tangent plane, evening out triangles without
//!   shrinking the surface.

use glam::DVec3;
use rayon::prelude::*;

use crate::topology::Topology;

/// Step of one tangential smoothing iteration.
const TANGENTIAL_STEP: f64 = 0.5;

/// Delta scales after `iterations` of `a_i <- min(a_i, mean of a over i and its neighbours)`;
/// vertices outside `roi` keep their scale.
pub fn smoothed_scales(
    topology: &Topology,
    scales: &[f64],
    iterations: u32,
    roi: Option<&[bool]>,
) -> Vec<f64> {
    let ids = flagged(scales.len(), roi);
    let mut current = scales.to_vec();
    for _ in 0..iterations {
        jacobi_step(&ids, &mut current, |v, previous| {
            let neighbors = topology.neighbors(v);
            let sum: f64 = neighbors.iter().map(|&n| previous[n as usize]).sum();
            let own = previous[v as usize];
            own.min((own + sum) / (1 + neighbors.len()) as f64)
        });
    }
    current
}

/// One Jacobi iteration over the vertices `ids`: every new value is computed from `values`
/// as the previous iteration left them, then all are written.
fn jacobi_step<T: Copy>(ids: &[u32], values: &mut [T], update: impl Fn(u32, &[T]) -> T) {
    let updated: Vec<T> = ids.iter().map(|&v| update(v, values)).collect();
    for (&v, value) in ids.iter().zip(updated) {
        values[v as usize] = value;
    }
}

/// The vertices `0..count` flagged in `flags` (all of them without flags), ascending.
fn flagged(count: usize, flags: Option<&[bool]>) -> Vec<u32> {
    (0..count as u32)
        .filter(|&v| flags.is_none_or(|f| f[v as usize]))
        .collect()
}

/// Vertices whose scale, or a neighbour's, is below 1 (the regions collision changed).
pub fn affected_vertices(topology: &Topology, scales: &[f64], roi: Option<&[bool]>) -> Vec<bool> {
    (0..scales.len())
        .into_par_iter()
        .map(|v| {
            let inside = roi.is_none_or(|r| r[v]);
            let lowered = |u: u32| scales[u as usize] < 1.0;
            inside
                && (lowered(v as u32) || topology.neighbors(v as u32).iter().any(|&n| lowered(n)))
        })
        .collect()
}

/// Positions after `iterations` of tangential smoothing of the `affected` vertices of the
/// triangle mesh at `positions`.
pub fn tangential_target(
    topology: &Topology,
    positions: &[DVec3],
    affected: &[bool],
    iterations: u32,
) -> Vec<DVec3> {
    let ids: Vec<u32> = flagged(positions.len(), Some(affected))
        .into_iter()
        .filter(|&v| !topology.neighbors(v).is_empty())
        .collect();
    // Only the triangles at an affected vertex shape the normals used.
    let triangles: Vec<[u32; 3]> = topology
        .triangles
        .iter()
        .filter(|t| t.iter().any(|&v| affected[v as usize]))
        .copied()
        .collect();
    let mut current = positions.to_vec();
    for _ in 0..iterations {
        let normals = vertex_normals(&triangles, &current);
        jacobi_step(&ids, &mut current, |v, previous| {
            let neighbors = topology.neighbors(v);
            let sum: DVec3 = neighbors.iter().map(|&n| previous[n as usize]).sum();
            let own = previous[v as usize];
            let offset = sum / neighbors.len() as f64 - own;
            let n = normals[v as usize].normalize_or_zero();
            let tangential = offset - n * n.dot(offset);
            own + tangential * TANGENTIAL_STEP
        });
    }
    current
}

/// Area-weighted vertex normals (not normalised) from `triangles`: the exact sums of their
/// normals at each corner, in triangle order.
fn vertex_normals(triangles: &[[u32; 3]], positions: &[DVec3]) -> Vec<DVec3> {
    let mut normals = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let n = (b - a).cross(c - a);
        for &v in t {
            normals[v as usize] += n;
        }
    }
    normals
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wavy `n x n` grid of quads, its welded positions in double precision.
    fn wavy_grid(n: u32) -> (Topology, Vec<DVec3>) {
        let topology = crate::topology::quad_grid(n, |i| ((i * 7919) % 13) as f32 * 0.05);
        let points = topology.positions.iter().map(|p| p.as_dvec3()).collect();
        (topology, points)
    }

    /// Every vertex updated from a full copy of the previous iteration, as the definitions
    /// say, restricted to `flags`.
    fn reference_scales(t: &Topology, scales: &[f64], iterations: u32, roi: &[bool]) -> Vec<f64> {
        let mut current = scales.to_vec();
        for _ in 0..iterations {
            let previous = current.clone();
            for v in (0..current.len()).filter(|&v| roi[v]) {
                let nb = t.neighbors(v as u32);
                let sum: f64 = nb.iter().map(|&n| previous[n as usize]).sum();
                current[v] = previous[v].min((previous[v] + sum) / (1 + nb.len()) as f64);
            }
        }
        current
    }

    fn reference_tangential(t: &Topology, p: &[DVec3], affected: &[bool], it: u32) -> Vec<DVec3> {
        let mut current = p.to_vec();
        for _ in 0..it {
            let normals: Vec<DVec3> = vertex_normals(&t.triangles, &current)
                .into_iter()
                .map(DVec3::normalize_or_zero)
                .collect();
            let previous = current.clone();
            for v in (0..p.len()).filter(|&v| affected[v]) {
                let nb = t.neighbors(v as u32);
                let sum: DVec3 = nb.iter().map(|&n| previous[n as usize]).sum();
                let offset = sum / nb.len() as f64 - previous[v];
                let n = normals[v];
                current[v] = previous[v] + (offset - n * n.dot(offset)) * TANGENTIAL_STEP;
            }
        }
        current
    }

    #[test]
    fn restricted_updates_equal_whole_mesh_iterations() {
        let (topology, points) = wavy_grid(12);
        let count = points.len();
        let scales: Vec<f64> = (0..count).map(|v| [1.0, 0.3, 1.0, 0.0][v % 4]).collect();
        let roi: Vec<bool> = (0..count).map(|v| v % 5 != 0).collect();
        for iterations in [0, 1, 3] {
            let expected = reference_scales(&topology, &scales, iterations, &roi);
            let found = smoothed_scales(&topology, &scales, iterations, Some(&roi));
            assert_eq!(found, expected, "{iterations} iterations");
            let everywhere = vec![true; count];
            let expected = reference_scales(&topology, &scales, iterations, &everywhere);
            assert_eq!(
                smoothed_scales(&topology, &scales, iterations, None),
                expected
            );
        }
        let affected = affected_vertices(&topology, &scales, Some(&roi));
        assert!(affected.iter().any(|&a| a) && !affected.iter().all(|&a| a));
        for iterations in [1, 2] {
            let expected = reference_tangential(&topology, &points, &affected, iterations);
            let found = tangential_target(&topology, &points, &affected, iterations);
            assert_eq!(found, expected, "{iterations} iterations");
            let unmoved = (0..count).filter(|&v| !affected[v]);
            assert!(unmoved.clone().all(|v| found[v] == points[v]));
            assert!((0..count).any(|v| found[v] != points[v]));
        }
    }
}
