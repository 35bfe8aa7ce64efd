//! Skinning: linear blend and dual quaternion skinning with K influences per vertex, and the
//! simple rigid (nearest bone) weights the paper relies on, computed from a skeleton.
//!
//! The deformer skins welded vertices: each one uses the influences of its representative
//! input vertex (the first input vertex at that position, see [`crate::topology`]), so
//! duplicates at a seam always move together even if their painted weights differ.

use glam::{Affine3A, Mat4, Quat, Vec3, Vec3A};

use crate::error::{Error, Result};

/// Bone influences of every input vertex, validated and normalised.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// Number of bones; bone indices are below it.
    pub bone_count: usize,
    /// Inverse bind matrix of each bone (identity when the caller gave none).
    pub inverse_bind: Vec<Mat4>,
    /// Influences per vertex, K >= 1.
    pub influences: usize,
    /// `vertex * K + k` -> bone index.
    pub bone_indices: Vec<u32>,
    /// `vertex * K + k` -> weight; each vertex's weights sum to 1 (a vertex with all-zero
    /// weights follows bone `bone_indices[vertex * K]` rigidly).
    pub bone_weights: Vec<f32>,
}

impl Skin {
    /// Validates (finite, non-negative weights; bone indices in range; lengths agree with
    /// `vertex_count * influences`) and normalises the weights. A vertex whose weights are all
    /// zero gets weight 1 on its first listed bone, so it follows that bone rigidly.
    pub fn new(
        vertex_count: usize,
        bone_count: usize,
        inverse_bind: Option<Vec<Mat4>>,
        influences: usize,
        bone_indices: Vec<u32>,
        bone_weights: Vec<f32>,
    ) -> Result<Self> {
        if influences == 0 {
            return Err(Error::invalid("influences per vertex must be at least 1"));
        }
        let inverse_bind = inverse_bind.unwrap_or_else(|| vec![Mat4::IDENTITY; bone_count]);
        check_skin_lengths(
            vertex_count,
            bone_count,
            influences,
            &inverse_bind,
            &bone_indices,
            &bone_weights,
        )?;
        check_skin_values(bone_count, &inverse_bind, &bone_indices, &bone_weights)?;
        let mut bone_weights = bone_weights;
        for row in bone_weights.chunks_exact_mut(influences) {
            normalise_row(row);
        }
        Ok(Self {
            bone_count,
            inverse_bind,
            influences,
            bone_indices,
            bone_weights,
        })
    }

    /// Number of vertices this skin covers.
    pub fn vertex_count(&self) -> usize {
        self.bone_weights.len() / self.influences
    }

    /// The influences of the given vertices (one row per entry of `vertices`), keeping only
    /// the non-zero weights so skinning loops skip nothing at run time (rows are padded with
    /// zero weights on the row's first bone up to the largest count used).
    pub fn influences_of(&self, vertices: &[u32]) -> Influences {
        let k = self.influences;
        let used = |v: u32| -> usize {
            let row = &self.bone_weights[v as usize * k..(v as usize + 1) * k];
            row.iter().filter(|&&w| w > 0.0).count().max(1)
        };
        let per_vertex = vertices.iter().map(|&v| used(v)).max().unwrap_or(1);
        let mut bone_indices = Vec::with_capacity(vertices.len() * per_vertex);
        let mut bone_weights = Vec::with_capacity(vertices.len() * per_vertex);
        for &v in vertices {
            let range = v as usize * k..(v as usize + 1) * k;
            let (ids, ws) = (&self.bone_indices[range.clone()], &self.bone_weights[range]);
            let start = bone_indices.len();
            for (&b, &w) in ids.iter().zip(ws).filter(|(_, w)| **w > 0.0) {
                bone_indices.push(b);
                bone_weights.push(w);
            }
            let first = bone_indices.get(start).copied().unwrap_or(ids[0]);
            bone_indices.resize(start + per_vertex, first);
            bone_weights.resize(start + per_vertex, 0.0);
        }
        Influences {
            per_vertex,
            bone_indices,
            bone_weights,
        }
    }
}

/// Lengths of the skin arrays must agree with the vertex, bone and influence counts.
fn check_skin_lengths(
    vertex_count: usize,
    bone_count: usize,
    influences: usize,
    inverse_bind: &[Mat4],
    bone_indices: &[u32],
    bone_weights: &[f32],
) -> Result<()> {
    let expected = vertex_count.checked_mul(influences).ok_or_else(|| {
        Error::invalid(format!(
            "{vertex_count} vertices x {influences} influences overflows"
        ))
    })?;
    if inverse_bind.len() != bone_count {
        return Err(Error::count_mismatch(format!(
            "{} inverse bind matrices for {bone_count} bones",
            inverse_bind.len()
        )));
    }
    for (name, len) in [
        ("bone_indices", bone_indices.len()),
        ("bone_weights", bone_weights.len()),
    ] {
        if len != expected {
            return Err(Error::count_mismatch(format!(
                "{name} has {len} entries, expected {vertex_count} vertices x {influences} influences = {expected}"
            )));
        }
    }
    Ok(())
}

/// Matrices and weights must be finite, weights non-negative, bone indices in range.
fn check_skin_values(
    bone_count: usize,
    inverse_bind: &[Mat4],
    bone_indices: &[u32],
    bone_weights: &[f32],
) -> Result<()> {
    if let Some(j) = inverse_bind.iter().position(|m| !m.is_finite()) {
        return Err(Error::non_finite(format!(
            "inverse_bind_matrices[{j}] is not finite"
        )));
    }
    if let Some(i) = bone_weights.iter().position(|w| !w.is_finite()) {
        return Err(Error::non_finite(format!(
            "bone_weights[{i}] = {} is not finite",
            bone_weights[i]
        )));
    }
    if let Some(i) = bone_weights.iter().position(|&w| w < 0.0) {
        return Err(Error::invalid(format!(
            "bone_weights[{i}] = {} is negative",
            bone_weights[i]
        )));
    }
    if let Some(i) = bone_indices.iter().position(|&b| b as usize >= bone_count) {
        return Err(Error::out_of_range(format!(
            "bone_indices[{i}] = {} is out of range for {bone_count} bones",
            bone_indices[i]
        )));
    }
    Ok(())
}

/// Scales a row of weights to sum 1; an all-zero row becomes `[1, 0, ...]`.
fn normalise_row(row: &mut [f32]) {
    let sum: f32 = row.iter().sum();
    if sum > 0.0 && sum.is_finite() {
        row.iter_mut().for_each(|w| *w /= sum);
    } else {
        row.fill(0.0);
        row[0] = 1.0;
    }
}

/// Per-vertex influences laid out for skinning: `per_vertex` entries per row, rows padded with
/// zero weights.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Influences {
    /// Entries per row.
    pub per_vertex: usize,
    /// Bone of each entry.
    pub bone_indices: Vec<u32>,
    /// Weight of each entry (rows sum to 1).
    pub bone_weights: Vec<f32>,
}

impl Influences {
    /// Number of rows (vertices).
    pub fn vertex_count(&self) -> usize {
        self.bone_weights.len() / self.per_vertex.max(1)
    }

    /// The bones and weights of rows `first..first + count`, one pair of slices per row.
    fn rows(&self, first: usize, count: usize) -> impl Iterator<Item = (&[u32], &[f32])> {
        let k = self.per_vertex;
        let entries = first * k..(first + count) * k;
        let ids = self.bone_indices[entries.clone()].chunks_exact(k);
        ids.zip(self.bone_weights[entries].chunks_exact(k))
    }

    /// Linear blend skinning of rows `first..first + out.len()`: `out[i] = Σ w (M_b rest[i])`.
    /// `rest` holds the rest positions of the same rows.
    pub fn linear_blend(
        &self,
        matrices: &[Affine3A],
        rest: &[Vec3A],
        first: usize,
        out: &mut [Vec3A],
    ) {
        let rows = self.rows(first, out.len());
        for ((o, &p), (ids, ws)) in out.iter_mut().zip(rest).zip(rows) {
            let mut sum = Vec3A::ZERO;
            for (&b, &w) in ids.iter().zip(ws) {
                sum += w * matrices[b as usize].transform_point3a(p);
            }
            *o = sum;
        }
    }

    /// Dual quaternion skinning of rows `first..first + out.len()` with one [`DualQuat`] per
    /// bone; quaternions are flipped onto the hemisphere of the row's first bone before
    /// blending, so a vertex between bones rotated by more than 180° does not collapse.
    pub fn dual_quaternion(
        &self,
        bones: &[DualQuat],
        rest: &[Vec3A],
        first: usize,
        out: &mut [Vec3A],
    ) {
        let rows = self.rows(first, out.len());
        for ((o, &p), (ids, ws)) in out.iter_mut().zip(rest).zip(rows) {
            let pivot = bones[ids[0] as usize].real;
            let (mut real, mut dual) = (
                Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
                Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
            );
            for (&b, &w) in ids.iter().zip(ws) {
                let q = bones[b as usize];
                let w = if q.real.dot(pivot) < 0.0 { -w } else { w };
                real += q.real * w;
                dual += q.dual * w;
            }
            let blended = DualQuat { real, dual }
                .normalised()
                .unwrap_or(bones[ids[0] as usize]);
            *o = blended.transform_point3a(p);
        }
    }
}

/// A unit dual quaternion `real + ε dual`: rotation `real`, translation `2 dual real*`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualQuat {
    /// Rotation part (unit quaternion).
    pub real: Quat,
    /// Translation part: `0.5 (0, t) real`.
    pub dual: Quat,
}

impl DualQuat {
    /// The rigid part of an affine transform: its rotation (after removing scale) and its
    /// translation. Scale and shear are ignored.
    pub fn from_affine(m: &Affine3A) -> Self {
        let (_, rotation, translation) = m.to_scale_rotation_translation();
        let rotation = rotation.normalize();
        let rotation = if rotation.is_finite() {
            rotation
        } else {
            Quat::IDENTITY
        };
        let t = Quat::from_xyzw(translation.x, translation.y, translation.z, 0.0);
        Self {
            real: rotation,
            dual: (t * rotation) * 0.5,
        }
    }

    /// Divides by the length of the real part; `None` when it is (nearly) zero.
    fn normalised(self) -> Option<Self> {
        let len = self.real.length();
        (len > 1e-6).then(|| Self {
            real: self.real * (1.0 / len),
            dual: self.dual * (1.0 / len),
        })
    }

    /// Rotates then translates `p`.
    pub fn transform_point3a(&self, p: Vec3A) -> Vec3A {
        let t = (self.dual * self.real.conjugate()) * 2.0;
        self.real * p + Vec3A::new(t.x, t.y, t.z)
    }
}

/// Skinning matrices `world_j * inverse_bind_j` as affine transforms (the projective row of a
/// 4x4 matrix is ignored).
pub fn skinning_matrices(bone_world: &[Mat4], inverse_bind: &[Mat4], out: &mut [Affine3A]) {
    for ((o, w), ib) in out.iter_mut().zip(bone_world).zip(inverse_bind) {
        *o = Affine3A::from_mat4(*w * *ib);
    }
}

/// A skeleton for [`rigid_weights`]: joint positions in the rest pose and parent indices
/// (`-1` for roots).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// Rest position of each joint.
    pub joint_positions: Vec<Vec3>,
    /// Parent joint of each joint, `-1` for a root.
    pub parents: Vec<i32>,
}

/// Rigid (one influence, weight 1) skin weights: each vertex follows the bone (parent joint to
/// child joint segment) nearest to it. A joint without children counts as a point bone.
///
/// The segment from joint `p` to its child `c` is moved by joint `p` (a joint's transform
/// carries the bone that starts at it), so a vertex nearest that segment gets bone index `p`;
/// a vertex nearest a childless joint `j` gets `j`. Ties go to point bones first, so the
/// vertices beyond a leaf joint (closest to the end of its parent's segment) follow the leaf;
/// other ties go to the segment with the lower child joint index. Returns `(bone_indices, bone_weights)` with one
/// influence per vertex, ready for [`Skin::new`] with `influences = 1`.
pub fn rigid_weights(rest_positions: &[Vec3], skeleton: &Skeleton) -> Result<(Vec<u32>, Vec<f32>)> {
    let bones = skeleton_segments(skeleton)?;
    crate::error::check_finite_points(rest_positions, "rest_positions")?;
    let indices = rest_positions
        .iter()
        .map(|&p| {
            let mut best = (f32::INFINITY, 0u32);
            for &(a, b, bone) in &bones {
                let d = distance_squared_to_segment(p, a, b);
                if d < best.0 {
                    best = (d, bone);
                }
            }
            best.1
        })
        .collect();
    Ok((indices, vec![1.0; rest_positions.len()]))
}

/// Validates a skeleton and lists its bones as `(start, end, bone index)` segments.
fn skeleton_segments(skeleton: &Skeleton) -> Result<Vec<(Vec3, Vec3, u32)>> {
    let n = skeleton.joint_positions.len();
    if n == 0 {
        return Err(Error::invalid("the skeleton has no joints"));
    }
    if skeleton.parents.len() != n {
        return Err(Error::count_mismatch(format!(
            "{} parents for {n} joints",
            skeleton.parents.len()
        )));
    }
    crate::error::check_finite_points(&skeleton.joint_positions, "joint_positions")?;
    let mut has_child = vec![false; n];
    for (c, &p) in skeleton.parents.iter().enumerate() {
        if p < -1 || p as i64 >= n as i64 || p as i64 == c as i64 {
            return Err(Error::out_of_range(format!(
                "parents[{c}] = {p} is not -1 or another joint of {n}"
            )));
        }
        if p >= 0 {
            has_child[p as usize] = true;
        }
    }
    let pos = &skeleton.joint_positions;
    let points = (0..n)
        .filter(|&j| !has_child[j])
        .map(|j| (pos[j], pos[j], j as u32));
    let segments = (0..n).filter_map(|c| {
        let p = usize::try_from(skeleton.parents[c]).ok()?;
        Some((pos[p], pos[c], p as u32))
    });
    Ok(points.chain(segments).collect())
}

/// Squared distance from `p` to the segment `a`-`b` (a point when `a == b`).
fn distance_squared_to_segment(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance_squared(a + t * ab)
}

#[cfg(test)]
mod tests;
