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
    bumpy_grid_of(4)
}

/// A bumpy `side` x `side` grid of quads, wound counter-clockwise seen from +Z.
fn bumpy_grid_of(side: u32) -> (Topology, Vec<Vec3A>) {
    let positions: Vec<Vec3> = (0..side * side)
        .map(|i| {
            Vec3::new(
                (i % side) as f32,
                (i / side) as f32,
                ((i * 7) % 5) as f32 * 0.1,
            )
        })
        .collect();
    let mut indices = Vec::new();
    for y in 0..side - 1 {
        for x in 0..side - 1 {
            let i = y * side + x;
            indices.extend([i, i + 1, i + side + 1, i + side]);
        }
    }
    let quads = vec![4; ((side - 1) * (side - 1)) as usize];
    build(&positions, Some(&quads), &indices)
}

/// Two triangles folded flat onto each other (normals cancel), a 2-gon, an isolated vertex,
/// and a vertex whose neighbours all coincide with it; welded, or not with a negative
/// `weld_tolerance`.
fn degenerate_mesh(weld_tolerance: f32) -> (Topology, Vec<Vec3A>) {
    let positions = [
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(9.0, 9.0, 9.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
    ];
    let faces = FaceList {
        sizes: Some(&[3, 3, 2, 3]),
        indices: &[0, 1, 2, 0, 2, 1, 3, 4, 4, 5, 6],
    };
    let t = Topology::build(&positions, faces, weld_tolerance).unwrap();
    let p = t.positions.iter().map(|&p| p.into()).collect();
    (t, p)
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

/// The frame of `v` computed vertex by vertex in one pass, as `FrameBuilder::frame` did
/// before frames were made in blocks: the reference the block path must equal bit for bit.
fn reference_frame(frames: &FrameBuilder, points: &[Vec3A], v: usize) -> Frame {
    let here = points[v];
    let corners =
        &frames.corners[frames.corner_offsets[v] as usize..frames.corner_offsets[v + 1] as usize];
    let mut normal = Vec3A::ZERO;
    for &[next, prev] in corners {
        normal += (points[next as usize] - here).cross(points[prev as usize] - here);
    }
    let neighbours = &frames.neighbor_indices
        [frames.neighbor_offsets[v] as usize..frames.neighbor_offsets[v + 1] as usize];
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

#[test]
fn frames_deltas_and_restore_equal_the_vertex_by_vertex_frames_bit_for_bit() {
    // 71 x 71 = 5,041 vertices: more than one parallel chunk, the last chunk and the last
    // block of frames partial. The degenerate meshes at their own points too (coinciding
    // neighbours, the fold whose normals cancel), then moved.
    let meshes = [
        bumpy_grid_of(71),
        bumpy_grid(),
        degenerate_mesh(DEFAULT_WELD_TOLERANCE),
        degenerate_mesh(-1.0),
    ];
    let bits = |v: Vec3A| v.to_array().map(f32::to_bits);
    let frame_bits = |f: &Frame| [f.tangent, f.bitangent, f.normal].map(bits);
    for (t, rest) in &meshes {
        let frames = FrameBuilder::new(t);
        let moved: Vec<Vec3A> = (rest.iter().enumerate())
            .map(|(i, &x)| x * Vec3A::new(0.9, 1.1, 0.5) + Vec3A::splat((i % 3) as f32 * 0.01))
            .collect();
        let n = rest.len();
        for mush in [rest, &moved] {
            for parallel in [false, true] {
                let mut deltas = vec![Vec3A::ZERO; n];
                frames.deltas(rest, mush, &mut deltas, parallel);
                let mut out = vec![Vec3::ZERO; n];
                frames.restore(mush, rest, &mut out, parallel);
                for v in 0..n {
                    let frame = reference_frame(&frames, mush, v);
                    assert_eq!(
                        frame_bits(&frames.frame(mush, v)),
                        frame_bits(&frame),
                        "{v}"
                    );
                    assert_eq!(
                        bits(deltas[v]),
                        bits(frame.to_local(rest[v] - mush[v])),
                        "{v}"
                    );
                    let restored = mush[v] + frame.to_world(rest[v]);
                    assert_eq!(bits(out[v].into()), bits(restored), "{v}");
                }
            }
        }
    }
}

#[test]
fn degenerate_vertices_get_finite_frames() {
    for (t, p) in [
        degenerate_mesh(DEFAULT_WELD_TOLERANCE),
        degenerate_mesh(-1.0),
    ] {
        let frames = FrameBuilder::new(&t);
        for v in 0..t.vertex_count() {
            assert_orthonormal(&frames.frame(&p, v));
        }
    }
}
