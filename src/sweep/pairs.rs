//! Candidate pairs of one sweep: the broad phase's vertex-face and edge-edge candidates as
//! four vertex ids each, and the map from a vertex to the pairs it belongs to (which pairs
//! must be recomputed when that vertex freezes).

use glam::DVec3;
use rayon::prelude::*;

use crate::ccd::broad::SweptMesh;
use crate::ccd::focused::sorted_candidates;
use crate::ccd::narrow::{CcdOptions, CcdResult, edge_edge_ccd, vertex_face_ccd};
use crate::sweep::CollisionKind;

/// A candidate pair: its kind and its four vertices in the order [`CollisionKind`] describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pair {
    /// Vertex-face or edge-edge.
    pub kind: CollisionKind,
    /// The four (distinct) vertices.
    pub vertices: [u32; 4],
}

impl Pair {
    /// The narrow phase for this pair's kind.
    pub fn ccd(&self, start: [DVec3; 4], end: [DVec3; 4], options: &CcdOptions) -> CcdResult {
        match self.kind {
            CollisionKind::VertexFace => vertex_face_ccd(start, end, options),
            CollisionKind::EdgeEdge => edge_edge_ccd(start, end, options),
        }
    }
}

/// All candidate pairs of the motion of `mesh`, boxes (and diagonal extents) grown by
/// `margin`; pairs in which no vertex moves are left out, and with a `focus`, pairs without a
/// vertex in it. Sorted (vertex-face pairs first, each kind by its element ids), whatever the
/// thread count: events at equal times are taken in pair order, so a canonical order keeps
/// results reproducible.
pub fn candidate_pairs(mesh: &SweptMesh<'_>, margin: f64, focus: Option<&[bool]>) -> Vec<Pair> {
    let found = sorted_candidates(mesh, margin, focus);
    let (vf, ee) = (&found.vertex_face, &found.edge_edge);
    let vertex_face = vf.keys.par_iter().map(|&key| {
        let [v, t] = vf.pair(key);
        let [a, b, c] = mesh.triangles[t as usize];
        Pair {
            kind: CollisionKind::VertexFace,
            vertices: [v, a, b, c],
        }
    });
    let edge_edge = ee.keys.par_iter().map(|&key| {
        let [a, b] = ee.pair(key);
        let (ea, eb) = (mesh.edges[a as usize], mesh.edges[b as usize]);
        Pair {
            kind: CollisionKind::EdgeEdge,
            vertices: [ea[0], ea[1], eb[0], eb[1]],
        }
    });
    vertex_face.chain(edge_edge).collect()
}

/// For every vertex, the indices of the pairs it belongs to (compressed rows).
#[derive(Clone, Debug, Default)]
pub struct VertexPairs {
    offsets: Vec<u32>,
    pairs: Vec<u32>,
}

impl VertexPairs {
    /// Builds the map for `vertex_count` vertices over the pairs whose `keep` flag is set.
    pub fn build(vertex_count: usize, pairs: &[Pair], keep: &[bool]) -> Self {
        let mut offsets = vec![0u32; vertex_count + 1];
        let kept = || pairs.iter().zip(keep).filter(|(_, k)| **k).map(|(p, _)| p);
        for pair in kept() {
            for &v in &pair.vertices {
                offsets[v as usize + 1] += 1;
            }
        }
        for v in 0..vertex_count {
            offsets[v + 1] += offsets[v];
        }
        let mut fill = offsets.clone();
        let mut indices = vec![0u32; offsets[vertex_count] as usize];
        for (index, pair) in pairs.iter().enumerate() {
            if !keep[index] {
                continue;
            }
            for &v in &pair.vertices {
                indices[fill[v as usize] as usize] = index as u32;
                fill[v as usize] += 1;
            }
        }
        Self {
            offsets,
            pairs: indices,
        }
    }

    /// The pairs vertex `v` belongs to.
    pub fn of(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.pairs[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }
}
