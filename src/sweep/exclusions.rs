//! Pairs the sweep leaves alone because their faces already intersect in the rest mesh
//! (artists' overlaps in tight creases, separate meshes meeting at a seam): resolving them
//! would freeze those regions on every frame.
//!
//! A vertex-face or edge-edge contact can change whether two faces intersect only for the
//! faces that contain its two elements (the vertex's faces and the triangle's face; the faces
//! of either edge). A candidate is excluded only when every one of those face pairs already
//! intersects in the rest mesh, so letting it pass can reshape rest overlaps but never add a
//! pair outside them. (Excluding a candidate when just one of those face pairs overlapped at
//! rest let a vertex of a seam pass through a triangle its other faces had never met: new
//! pairs on BCN_Epileptic.)

use std::collections::HashSet;

use glam::DVec3;

use crate::intersections::intersecting_face_pairs;
use crate::sweep::CollisionKind;
use crate::sweep::pairs::Pair;
use crate::topology::Topology;

/// The face pairs intersecting in the rest mesh and what is needed to test candidates
/// against them.
#[derive(Clone, Debug, Default)]
pub struct RestOverlaps {
    /// Intersecting input-face pairs `[f, g]`, `f < g`.
    face_pairs: HashSet<[u32; 2]>,
    /// Per welded vertex: is it a corner of a face in some intersecting pair?
    touched: Vec<bool>,
    /// Compressed rows: welded vertex -> input faces having it as a corner.
    face_offsets: Vec<u32>,
    faces: Vec<u32>,
}

impl RestOverlaps {
    /// Finds the intersecting face pairs of the rest mesh of `topology`, whose welded
    /// positions in double precision are `rest`.
    pub fn new(topology: &Topology, rest: &[DVec3]) -> Self {
        let pairs = intersecting_face_pairs(topology, rest);
        let vertex_count = topology.vertex_count();
        let face_count = topology.face_offsets.len().saturating_sub(1);
        let corners = |f: usize| {
            &topology.face_vertices
                [topology.face_offsets[f] as usize..topology.face_offsets[f + 1] as usize]
        };
        let mut touched = vec![false; vertex_count];
        for &[f, g] in &pairs {
            for &v in corners(f as usize).iter().chain(corners(g as usize)) {
                touched[v as usize] = true;
            }
        }
        let mut face_offsets = vec![0u32; vertex_count + 1];
        for f in 0..face_count {
            for &v in corners(f) {
                face_offsets[v as usize + 1] += 1;
            }
        }
        for v in 0..vertex_count {
            face_offsets[v + 1] += face_offsets[v];
        }
        let mut fill = face_offsets.clone();
        let mut faces = vec![0u32; face_offsets[vertex_count] as usize];
        for f in 0..face_count {
            for &v in corners(f) {
                faces[fill[v as usize] as usize] = f as u32;
                fill[v as usize] += 1;
            }
        }
        Self {
            face_pairs: pairs.into_iter().collect(),
            touched,
            face_offsets,
            faces,
        }
    }

    /// Number of intersecting face pairs in the rest mesh.
    pub fn face_pair_count(&self) -> usize {
        self.face_pairs.len()
    }

    /// Whether input faces `pair` (`[f, g]`, `f < g`) intersect in the rest mesh.
    pub fn contains(&self, pair: &[u32; 2]) -> bool {
        self.face_pairs.contains(pair)
    }

    /// Whether every face pair the candidate's contact could change intersects in the rest
    /// mesh (the faces containing its first element against those containing its second).
    pub fn excludes(&self, pair: &Pair) -> bool {
        if self.face_pairs.is_empty() || !pair.vertices.iter().all(|&v| self.touched[v as usize]) {
            return false;
        }
        let v = &pair.vertices;
        let (a, b): (&[u32], &[u32]) = match pair.kind {
            CollisionKind::VertexFace => (&v[..1], &v[1..]),
            CollisionKind::EdgeEdge => (&v[..2], &v[2..]),
        };
        let faces_b = self.faces_of(b);
        self.faces_of(a).iter().all(|&f| {
            faces_b
                .iter()
                .all(|&g| self.face_pairs.contains(&[f.min(g), f.max(g)]))
        })
    }

    /// The faces having every vertex of `element` as a corner.
    fn faces_of(&self, element: &[u32]) -> Vec<u32> {
        let of = |v: u32| {
            &self.faces
                [self.face_offsets[v as usize] as usize..self.face_offsets[v as usize + 1] as usize]
        };
        of(element[0])
            .iter()
            .copied()
            .filter(|f| element[1..].iter().all(|&v| of(v).contains(f)))
            .collect()
    }
}
