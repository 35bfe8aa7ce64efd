//! Per-vertex frames (normal, tangent, bitangent) on a smoothed mesh, the delta vectors of the
//! rest mesh in those frames, and their restoration on a deformed mush.
//!
//! The frame of welded vertex `i` on points `s`:
//! - normal `n`: the sum over the polygon corners at `i` of `(s_next − s_i) × (s_prev − s_i)`
//!   (area weighted, follows the polygons' winding), normalised;
//! - tangent `t`: the direction to the vertex's lowest-numbered neighbour, projected onto the
//!   plane of `n` and normalised (the next neighbours are tried if that one is along `n`);
//! - bitangent `b = n × t`.
//!
//! `F_i = [t b n]` is orthonormal and turns with the mesh, so the delta `d_i = F_iᵀ (x_i − s_i)`
//! stored at bind restores as `x_i = s_i + F_i d_i`. Degenerate cases never give NaN: a
//! vanishing normal falls back to a vector perpendicular to the first edge (or +Z without
//! edges), a tangent without a usable neighbour to any vector perpendicular to the normal.

use glam::{Vec3, Vec3A};

use crate::parallel::for_each_chunk;
use crate::topology::Topology;

/// An orthonormal frame: tangent, bitangent, normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Unit tangent.
    pub tangent: Vec3A,
    /// Unit bitangent, `normal × tangent`.
    pub bitangent: Vec3A,
    /// Unit normal.
    pub normal: Vec3A,
}

impl Frame {
    /// Coordinates of the world vector `v` in this frame (`Fᵀ v`).
    pub fn to_local(&self, v: Vec3A) -> Vec3A {
        Vec3A::new(
            self.tangent.dot(v),
            self.bitangent.dot(v),
            self.normal.dot(v),
        )
    }

    /// The world vector of local coordinates `d` (`F d`).
    pub fn to_world(&self, d: Vec3A) -> Vec3A {
        self.tangent * d.x + self.bitangent * d.y + self.normal * d.z
    }
}

/// What frame building needs of the topology: the two neighbours of each polygon corner at
/// each vertex, and the neighbour lists (for the tangent).
#[derive(Clone, Debug, Default)]
pub struct FrameBuilder {
    corner_offsets: Vec<u32>,
    corners: Vec<[u32; 2]>,
    neighbor_offsets: Vec<u32>,
    neighbor_indices: Vec<u32>,
}

impl FrameBuilder {
    /// Collects the corners (`[next, prev]` around each polygon) at every welded vertex.
    /// Corners of degenerate faces and corners whose neighbours repeat the vertex are skipped.
    pub fn new(topology: &Topology) -> Self {
        let n = topology.vertex_count();
        let mut corner_offsets = vec![0u32; n + 1];
        for_each_corner(topology, |v, _| corner_offsets[v as usize + 1] += 1);
        for v in 0..n {
            corner_offsets[v + 1] += corner_offsets[v];
        }
        let mut fill = corner_offsets.clone();
        let mut corners = vec![[0u32; 2]; corner_offsets[n] as usize];
        for_each_corner(topology, |v, pair| {
            corners[fill[v as usize] as usize] = pair;
            fill[v as usize] += 1;
        });
        Self {
            corner_offsets,
            corners,
            neighbor_offsets: topology.neighbor_offsets.clone(),
            neighbor_indices: topology.neighbor_indices.clone(),
        }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.corner_offsets.len() - 1
    }

    /// The frame of vertex `v` on `points` (one per welded vertex).
    pub fn frame(&self, points: &[Vec3A], v: usize) -> Frame {
        let here = points[v];
        let corners =
            &self.corners[self.corner_offsets[v] as usize..self.corner_offsets[v + 1] as usize];
        let mut normal = Vec3A::ZERO;
        for &[next, prev] in corners {
            normal += (points[next as usize] - here).cross(points[prev as usize] - here);
        }
        let neighbours = &self.neighbor_indices
            [self.neighbor_offsets[v] as usize..self.neighbor_offsets[v + 1] as usize];
        let normal = unit(normal).unwrap_or_else(|| fallback_normal(points, here, neighbours));
        let tangent = neighbours
            .iter()
            .find_map(|&n| {
                let e = points[n as usize] - here;
                unit(e - normal * normal.dot(e))
            })
            .unwrap_or_else(|| normal.any_orthonormal_vector());
        Frame {
            tangent,
            bitangent: normal.cross(tangent),
            normal,
        }
    }

    /// Delta vectors `d_i = F_iᵀ (rest_i − mush_i)`, frames taken on `mush`.
    pub fn deltas(&self, rest: &[Vec3A], mush: &[Vec3A], out: &mut [Vec3A], parallel: bool) {
        for_each_chunk(parallel, out, |first, chunk| {
            for (i, d) in chunk.iter_mut().enumerate() {
                let v = first + i;
                *d = self.frame(mush, v).to_local(rest[v] - mush[v]);
            }
        });
    }

    /// Restores positions `out_i = mush_i + F_i d_i` with frames taken on `mush`.
    pub fn restore(&self, mush: &[Vec3A], deltas: &[Vec3A], out: &mut [Vec3], parallel: bool) {
        for_each_chunk(parallel, out, |first, chunk| {
            let rows = first..first + chunk.len();
            for ((o, v), &d) in chunk.iter_mut().zip(rows.clone()).zip(&deltas[rows]) {
                *o = (mush[v] + self.frame(mush, v).to_world(d)).into();
            }
        });
    }
}

/// Calls `f(vertex, [next, prev])` for every usable polygon corner, face after face.
fn for_each_corner(topology: &Topology, mut f: impl FnMut(u32, [u32; 2])) {
    for face in (0..topology.face_count()).filter(|&f| topology.is_face_connected(f)) {
        let corners = topology.face(face);
        let k = corners.len();
        for (c, &v) in corners.iter().enumerate() {
            let (next, prev) = (corners[(c + 1) % k], corners[(c + k - 1) % k]);
            if next != v && prev != v && next != prev {
                f(v, [next, prev]);
            }
        }
    }
}

/// `v` scaled to unit length, or `None` when its length is zero, subnormal or not finite.
#[inline]
fn unit(v: Vec3A) -> Option<Vec3A> {
    let len2 = v.length_squared();
    (len2 > f32::MIN_POSITIVE && len2.is_finite()).then(|| v * len2.sqrt().recip())
}

/// A normal for a vertex whose corners cancel out (flat fold, no faces): perpendicular to the
/// first non-zero edge to a neighbour, or +Z when there is none.
fn fallback_normal(points: &[Vec3A], here: Vec3A, neighbours: &[u32]) -> Vec3A {
    neighbours
        .iter()
        .find_map(|&n| (points[n as usize] - here).try_normalize())
        .map_or(Vec3A::Z, |e| e.any_orthonormal_vector())
}

#[cfg(test)]
mod tests;
