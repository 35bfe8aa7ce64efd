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
    /// The world axes (what a block of frames holds before it is made).
    const IDENTITY: Self = Self {
        tangent: Vec3A::X,
        bitangent: Vec3A::Y,
        normal: Vec3A::Z,
    };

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
        let normal = self.unit_normal(points, v, self.corner_normal_sum(points, v));
        frame_of(normal, self.tangent(points, v, normal))
    }

    /// The frames of the vertices `first..first + frames.len()` on `points`, stage by stage
    /// over the block (every normal sum, then every normalisation, then every tangent), each
    /// bit for bit [`FrameBuilder::frame`]'s. A vertex's frame is one long chain of
    /// dependent square roots and divisions; taken a stage at a time, those of different
    /// vertices overlap in the processor (at 53k vertices, restoring took about 0.7 times as
    /// long as vertex by vertex).
    fn frames_of_block(&self, points: &[Vec3A], first: usize, frames: &mut [Frame]) {
        let vertices = first..first + frames.len();
        for (f, v) in frames.iter_mut().zip(vertices.clone()) {
            f.normal = self.corner_normal_sum(points, v);
        }
        for (f, v) in frames.iter_mut().zip(vertices.clone()) {
            f.normal = self.unit_normal(points, v, f.normal);
        }
        for (f, v) in frames.iter_mut().zip(vertices) {
            *f = frame_of(f.normal, self.tangent(points, v, f.normal));
        }
    }

    /// Calls `f(v, frame)` for every vertex `v` of `first..first + count` with its frame on
    /// `points`, the frames made a block at a time ([`FrameBuilder::frames_of_block`]).
    fn for_each_frame(
        &self,
        points: &[Vec3A],
        first: usize,
        count: usize,
        mut f: impl FnMut(usize, &Frame),
    ) {
        let mut frames = [Frame::IDENTITY; FRAME_BLOCK];
        for start in (first..first + count).step_by(FRAME_BLOCK) {
            let block = &mut frames[..FRAME_BLOCK.min(first + count - start)];
            self.frames_of_block(points, start, block);
            for (k, frame) in block.iter().enumerate() {
                f(start + k, frame);
            }
        }
    }

    /// The sum over the polygon corners at `v` of `(s_next − s_v) × (s_prev − s_v)`.
    #[inline]
    fn corner_normal_sum(&self, points: &[Vec3A], v: usize) -> Vec3A {
        let here = points[v];
        let corners =
            &self.corners[self.corner_offsets[v] as usize..self.corner_offsets[v + 1] as usize];
        corners.iter().fold(Vec3A::ZERO, |normal, &[next, prev]| {
            normal + (points[next as usize] - here).cross(points[prev as usize] - here)
        })
    }

    /// The neighbours of `v`.
    #[inline]
    fn neighbours(&self, v: usize) -> &[u32] {
        &self.neighbor_indices
            [self.neighbor_offsets[v] as usize..self.neighbor_offsets[v + 1] as usize]
    }

    /// `sum` (of [`FrameBuilder::corner_normal_sum`]) normalised, or the fallback normal of
    /// `v` when it vanishes.
    #[inline]
    fn unit_normal(&self, points: &[Vec3A], v: usize, sum: Vec3A) -> Vec3A {
        unit(sum).unwrap_or_else(|| fallback_normal(points, points[v], self.neighbours(v)))
    }

    /// The tangent of `v` for the unit `normal`: the direction to its first usable neighbour
    /// in the normal's plane, else any vector perpendicular to the normal.
    #[inline]
    fn tangent(&self, points: &[Vec3A], v: usize, normal: Vec3A) -> Vec3A {
        let here = points[v];
        self.neighbours(v)
            .iter()
            .find_map(|&n| {
                let e = points[n as usize] - here;
                unit(e - normal * normal.dot(e))
            })
            .unwrap_or_else(|| normal.any_orthonormal_vector())
    }

    /// Delta vectors `d_i = F_iᵀ (rest_i − mush_i)`, frames taken on `mush`.
    pub fn deltas(&self, rest: &[Vec3A], mush: &[Vec3A], out: &mut [Vec3A], parallel: bool) {
        for_each_chunk(parallel, out, |first, chunk| {
            self.for_each_frame(mush, first, chunk.len(), |v, frame| {
                chunk[v - first] = frame.to_local(rest[v] - mush[v]);
            });
        });
    }

    /// Restores positions `out_i = mush_i + F_i d_i` with frames taken on `mush`.
    pub fn restore(&self, mush: &[Vec3A], deltas: &[Vec3A], out: &mut [Vec3], parallel: bool) {
        for_each_chunk(parallel, out, |first, chunk| {
            self.for_each_frame(mush, first, chunk.len(), |v, frame| {
                chunk[v - first] = (mush[v] + frame.to_world(deltas[v])).into();
            });
        });
    }
}

/// Vertices whose frames [`FrameBuilder::frames_of_block`] makes together: enough for the
/// processor to overlap their chains, few enough for the block to stay in L1.
const FRAME_BLOCK: usize = 16;

/// The frame of a unit `normal` and a unit `tangent` perpendicular to it.
#[inline]
fn frame_of(normal: Vec3A, tangent: Vec3A) -> Frame {
    Frame {
        tangent,
        bitangent: normal.cross(tangent),
        normal,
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
