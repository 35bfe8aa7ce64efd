//! Unit tests of frames: orientation, rotation covariance, delta round trip, fallbacks.

use super::*;
use crate::topology::{DEFAULT_WELD_TOLERANCE, FaceList};
use glam::Quat;

fn build(positions: &[Vec3], sizes: Option<&[u32]>, indices: &[u32]) -> (Topology, Vec<Vec3A>) {
    let faces = FaceList { sizes, indices };
    let t = Topology::build(positions, faces, DEFAULT_WELD_TOLERANCE).unwrap();
    let p = t.positions.iter().map(|&p| p.into()).collect();
    (t, p)
}

/// A bumpy 4 x 4 grid of quads, wound counter-clockwise seen from +Z.
fn bumpy_grid() -> (Topology, Vec<Vec3A>) {
    let positions: Vec<Vec3> = (0..16)
        .map(|i| Vec3::new((i % 4) as f32, (i / 4) as f32, ((i * 7) % 5) as f32 * 0.1))
        .collect();
    let mut indices = Vec::new();
    for y in 0..3 {
        for x in 0..3 {
            let i = y * 4 + x;
            indices.extend([i, i + 1, i + 5, i + 4]);
        }
    }
    build(&positions, Some(&[4; 9]), &indices)
}

fn assert_orthonormal(f: &Frame) {
    for v in [f.tangent, f.bitangent, f.normal] {
        assert!((v.length() - 1.0).abs() < 1e-5, "{f:?}");
    }
    assert!(f.tangent.dot(f.normal).abs() < 1e-5);
    assert!(f.tangent.cross(f.bitangent).distance(f.normal) < 1e-5);
}

#[test]
fn flat_counter_clockwise_grid_has_up_normals_and_tangents_to_the_first_neighbour() {
    let positions: Vec<Vec3> = (0..9)
        .map(|i| Vec3::new((i % 3) as f32, (i / 3) as f32, 0.0))
        .collect();
    let (t, p) = build(
        &positions,
        Some(&[4; 4]),
        &[0, 1, 4, 3, 1, 2, 5, 4, 3, 4, 7, 6, 4, 5, 8, 7],
    );
    let frames = FrameBuilder::new(&t);
    for v in 0..9 {
        let f = frames.frame(&p, v);
        assert_orthonormal(&f);
        assert!(f.normal.distance(Vec3A::Z) < 1e-6);
    }
    // Vertex 4's lowest neighbour is 1, straight down -Y.
    assert!(frames.frame(&p, 4).tangent.distance(-Vec3A::Y) < 1e-6);
}

#[test]
fn frames_turn_with_a_rotated_mesh() {
    let (t, p) = bumpy_grid();
    let frames = FrameBuilder::new(&t);
    let q = Quat::from_axis_angle(Vec3::new(0.3, -1.0, 0.2).normalize(), 1.9);
    let moved: Vec<Vec3A> = p
        .iter()
        .map(|&x| q * x + Vec3A::new(4.0, 5.0, -6.0))
        .collect();
    for v in 0..p.len() {
        let (a, b) = (frames.frame(&p, v), frames.frame(&moved, v));
        assert_orthonormal(&a);
        assert!((q * a.normal).distance(b.normal) < 1e-5);
        assert!((q * a.tangent).distance(b.tangent) < 1e-5);
        assert!((q * a.bitangent).distance(b.bitangent) < 1e-5);
    }
}

#[test]
fn deltas_restore_the_rest_points() {
    let (t, rest) = bumpy_grid();
    let frames = FrameBuilder::new(&t);
    let mush: Vec<Vec3A> = rest
        .iter()
        .map(|&x| x * Vec3A::new(0.9, 1.0, 0.5) + Vec3A::X * 0.1)
        .collect();
    let mut deltas = vec![Vec3A::ZERO; rest.len()];
    frames.deltas(&rest, &mush, &mut deltas, false);
    let mut out = vec![Vec3::ZERO; rest.len()];
    frames.restore(&mush, &deltas, &mut out, true);
    for (o, r) in out.iter().zip(&rest) {
        assert!(Vec3A::from(*o).distance(*r) < 1e-5);
    }
}

#[test]
fn degenerate_vertices_get_finite_frames() {
    // Two triangles folded flat onto each other (normals cancel), a 2-gon, an isolated vertex,
    // and a vertex whose neighbours all coincide with it.
    let positions = [
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(9.0, 9.0, 9.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
    ];
    let (t, p) = build(
        &positions,
        Some(&[3, 3, 2, 3]),
        &[0, 1, 2, 0, 2, 1, 3, 4, 4, 5, 6],
    );
    let faces = FaceList {
        sizes: Some(&[3, 3, 2, 3]),
        indices: &[0, 1, 2, 0, 2, 1, 3, 4, 4, 5, 6],
    };
    let unwelded = Topology::build(&positions, faces, -1.0).unwrap();
    let unwelded_points: Vec<Vec3A> = positions.iter().map(|&x| x.into()).collect();
    for (t, p) in [(&t, &p), (&unwelded, &unwelded_points)] {
        let frames = FrameBuilder::new(t);
        for v in 0..t.vertex_count() {
            assert_orthonormal(&frames.frame(p, v));
        }
    }
}
