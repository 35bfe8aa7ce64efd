//! Targets of the quality passes (the paper's section 4.3). Each target is only a goal: the
//! resolver moves towards it with a CCD-checked sweep, so no pass can create an intersection.
//!
//! - Delta-scale smoothing: lowers the scales next to frozen vertices towards their
//!   neighbours' so a frozen region fades out instead of creasing; scales never rise (a
//!   frozen vertex is not pushed back into its contact).
//! - Tangential smoothing: moves each vertex near a resolved region towards the average of
//!   its neighbours projected onto its tangent plane, evening out triangles without
//!   shrinking the surface.

use glam::DVec3;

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
    let mut current = scales.to_vec();
    for _ in 0..iterations {
        let previous = current.clone();
        for (v, scale) in current.iter_mut().enumerate() {
            if roi.is_some_and(|r| !r[v]) {
                continue;
            }
            let neighbors = topology.neighbors(v as u32);
            let sum: f64 = neighbors.iter().map(|&n| previous[n as usize]).sum();
            let mean = (previous[v] + sum) / (1 + neighbors.len()) as f64;
            *scale = previous[v].min(mean);
        }
    }
    current
}

/// Vertices whose scale, or a neighbour's, is below 1 (the regions collision changed).
pub fn affected_vertices(topology: &Topology, scales: &[f64], roi: Option<&[bool]>) -> Vec<bool> {
    (0..scales.len())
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
    let mut current = positions.to_vec();
    for _ in 0..iterations {
        let normals = vertex_normals(&topology.triangles, &current);
        let previous = current.clone();
        for (v, point) in current.iter_mut().enumerate() {
            let neighbors = topology.neighbors(v as u32);
            if !affected[v] || neighbors.is_empty() {
                continue;
            }
            let sum: DVec3 = neighbors.iter().map(|&n| previous[n as usize]).sum();
            let offset = sum / neighbors.len() as f64 - previous[v];
            let n = normals[v];
            let tangential = offset - n * n.dot(offset);
            *point = previous[v] + tangential * TANGENTIAL_STEP;
        }
    }
    current
}

/// Area-weighted unit vertex normals (zero where undefined).
fn vertex_normals(triangles: &[[u32; 3]], positions: &[DVec3]) -> Vec<DVec3> {
    let mut normals = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let n = (b - a).cross(c - a);
        for &v in t {
            normals[v as usize] += n;
        }
    }
    for n in &mut normals {
        *n = n.normalize_or_zero();
    }
    normals
}
