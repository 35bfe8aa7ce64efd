//! Unit tests of [`Topology::build`] on small meshes whose counts follow from their shape.

use super::*;
use crate::error::ErrorKind;

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

fn tris(positions: &[Vec3], indices: &[u32]) -> Result<Topology> {
    Topology::build(
        positions,
        FaceList {
            sizes: None,
            indices,
        },
        DEFAULT_WELD_TOLERANCE,
    )
}

fn polys(positions: &[Vec3], sizes: &[u32], indices: &[u32]) -> Result<Topology> {
    Topology::build(
        positions,
        FaceList {
            sizes: Some(sizes),
            indices,
        },
        DEFAULT_WELD_TOLERANCE,
    )
}

fn cube_corners() -> Vec<Vec3> {
    (0..8)
        .map(|i| v((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect()
}

/// The six outward quads of [`cube_corners`].
const CUBE_QUADS: [u32; 24] = [
    0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5,
];

#[test]
fn quad_cube_is_closed_and_manifold() {
    let t = polys(&cube_corners(), &[4; 6], &CUBE_QUADS).unwrap();
    let s = t.summary();
    assert_eq!(s.vertex_count, 8);
    assert_eq!(s.edge_count, 12);
    assert_eq!(s.face_count, 6);
    assert_eq!(s.triangle_count, 12);
    assert_eq!(s.boundary_edge_count, 0);
    assert_eq!(s.boundary_loop_count, 0);
    assert_eq!(s.nonmanifold_edge_count + s.nonmanifold_vertex_count, 0);
    assert_eq!(s.isolated_vertex_count + s.degenerate_face_count, 0);
    assert!(t.edge_face_counts.iter().all(|&c| c == 2));
    // Vertex 0 touches 1, 2 and 4 along cube edges; face diagonals are not edges.
    assert_eq!(t.neighbors(0), &[1, 2, 4]);
    for v in 0..8 {
        assert!(t.neighbors(v).windows(2).all(|w| w[0] < w[1]));
    }
}

#[test]
fn split_triangle_cube_welds_to_eight_vertices() {
    // Every quad gets its own four vertices (as at UV seams), then is split in two triangles.
    let corners = cube_corners();
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for quad in CUBE_QUADS.chunks(4) {
        let base = positions.len() as u32;
        positions.extend(quad.iter().map(|&c| corners[c as usize]));
        indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    let t = tris(&positions, &indices).unwrap();
    assert_eq!(t.weld_map.len(), 24);
    assert_eq!(t.vertex_count(), 8);
    // Triangle diagonals are edges here: 12 cube edges + 6 diagonals.
    assert_eq!(t.edges.len(), 18);
    assert_eq!(t.summary().boundary_edge_count, 0);
    // Representatives are the first input vertex at each position, in order of appearance.
    for (w, &r) in t.representatives.iter().enumerate() {
        assert_eq!(t.weld_map[r as usize], w as u32);
        assert!(t.weld_map[..r as usize].iter().all(|&m| m != w as u32));
    }
    assert!(t.representatives.windows(2).all(|p| p[0] < p[1]));
}

#[test]
fn welding_off_keeps_every_vertex() {
    let p = [v(0., 0., 0.), v(0., 0., 0.), v(1., 0., 0.)];
    let faces = FaceList {
        sizes: None,
        indices: &[0, 1, 2],
    };
    let t = Topology::build(&p, faces, -1.0).unwrap();
    assert_eq!(t.weld_map, vec![0, 1, 2]);
    let t = Topology::build(&p, faces, 0.0).unwrap();
    assert_eq!(t.weld_map, vec![0, 0, 1]);
    assert_eq!(t.degenerate_faces, vec![0]);
}

#[test]
fn tolerance_welds_near_points_to_the_earliest() {
    // Diagonal is 1 + tiny: a tolerance of 1e-3 welds points 1e-4 apart, not 1e-2 apart.
    let p = [
        v(0., 0., 0.),
        v(1., 0., 0.),
        v(1e-4, 0., 0.),
        v(1e-2, 0., 0.),
        v(1.0 - 1e-4, 0., 0.),
    ];
    let t = Topology::build(
        &p,
        FaceList {
            sizes: Some(&[]),
            indices: &[],
        },
        1e-3,
    )
    .unwrap();
    assert_eq!(t.weld_map, vec![0, 1, 0, 2, 1]);
    assert_eq!(t.representatives, vec![0, 1, 3]);
    assert_eq!(t.isolated_vertices, vec![0, 1, 2]);
}

#[test]
fn quad_grid_has_one_boundary_loop() {
    // 3 x 3 vertices, 2 x 2 quads.
    let positions: Vec<Vec3> = (0..9)
        .map(|i| v((i % 3) as f32, (i / 3) as f32, 0.))
        .collect();
    let indices = [0, 1, 4, 3, 1, 2, 5, 4, 3, 4, 7, 6, 4, 5, 8, 7];
    let t = polys(&positions, &[4; 4], &indices).unwrap();
    let s = t.summary();
    assert_eq!((s.vertex_count, s.edge_count, s.triangle_count), (9, 12, 8));
    assert_eq!(s.boundary_edge_count, 8);
    assert_eq!(s.boundary_loop_count, 1);
    let mut ring = t.boundary_loops[0].clone();
    assert_eq!(ring.len(), 8);
    ring.sort_unstable();
    assert_eq!(ring, vec![0, 1, 2, 3, 5, 6, 7, 8]);
    assert_eq!(t.neighbors(4), &[1, 3, 5, 7]);
    assert_eq!(t.boundary_vertex_mask().iter().filter(|&&b| b).count(), 8);
}

#[test]
fn median_edge_is_relative_to_the_rest_diagonal() {
    // A 3-4-5 triangle: edges 3, 4, 5, bounding-box diagonal 5.
    let triangle = [v(0., 0., 0.), v(3., 0., 0.), v(0., 4., 0.)];
    let t = tris(&triangle, &[0, 1, 2]).unwrap();
    assert!((t.median_edge_length() - 0.8).abs() < 1e-6);
    // Scaled by 8 it is the same fraction.
    let scaled: Vec<Vec3> = triangle.iter().map(|&p| p * 8.0).collect();
    let t = tris(&scaled, &[0, 1, 2]).unwrap();
    assert!((t.median_edge_length() - 0.8).abs() < 1e-6);
    // Two quads of width 1 and height 3: four edges of length 1, three of length 3, so the
    // median is 1 (of a diagonal sqrt(13)) whatever order the lengths come in.
    let positions: Vec<Vec3> = (0..6)
        .map(|i| v((i % 3) as f32, 3.0 * (i / 3) as f32, 0.))
        .collect();
    let t = polys(&positions, &[4, 4], &[0, 1, 4, 3, 1, 2, 5, 4]).unwrap();
    assert_eq!(t.edges.len(), 7);
    assert!((t.median_edge_length() - 1.0 / 13f32.sqrt()).abs() < 1e-6);
    // One quad of width 1 and height 3: lengths 1, 1, 3, 3, an even count, so the upper
    // middle one, 3, of a diagonal sqrt(10).
    let quad = [v(0., 0., 0.), v(1., 0., 0.), v(1., 3., 0.), v(0., 3., 0.)];
    let t = polys(&quad, &[4], &[0, 1, 2, 3]).unwrap();
    assert_eq!(t.edges.len(), 4);
    assert!((t.median_edge_length() - 3.0 / 10f32.sqrt()).abs() < 1e-6);
    // Only a degenerate face: no edge.
    let t = tris(&[v(0., 0., 0.), v(1., 0., 0.)], &[0, 1, 1]).unwrap();
    assert_eq!(t.median_edge_length(), 0.0);
    // Three coincident corners kept apart (welding off): edges, but a zero diagonal.
    let faces = FaceList {
        sizes: None,
        indices: &[0, 1, 2],
    };
    let t = Topology::build(&[v(1., 1., 1.); 3], faces, -1.0).unwrap();
    assert_eq!(t.edges.len(), 3);
    assert_eq!(t.median_edge_length(), 0.0);
}

#[test]
fn pentagon_is_fanned_into_three_triangles() {
    let positions: Vec<Vec3> = (0..5)
        .map(|i| {
            let a = i as f32 * std::f32::consts::TAU / 5.0;
            v(a.cos(), a.sin(), 0.)
        })
        .collect();
    let t = polys(&positions, &[5], &[0, 1, 2, 3, 4]).unwrap();
    assert_eq!(t.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    assert_eq!(t.triangle_faces, vec![0, 0, 0]);
    assert_eq!(t.edges.len(), 5);
    assert_eq!(t.boundary_loops.len(), 1);
    assert_eq!(t.neighbors(0), &[1, 4]);
}

#[test]
fn bowtie_vertex_is_nonmanifold() {
    let p = [
        v(0., 0., 0.),
        v(1., 0., 0.),
        v(1., 1., 0.),
        v(-1., 0., 0.),
        v(-1., -1., 0.),
    ];
    let t = tris(&p, &[0, 1, 2, 0, 3, 4]).unwrap();
    assert_eq!(t.nonmanifold_vertices, vec![0]);
    assert!(t.nonmanifold_edges.is_empty());
    assert_eq!(t.boundary_loops.len(), 2);
}

#[test]
fn fin_edge_is_nonmanifold() {
    let p = [
        v(0., 0., 0.),
        v(1., 0., 0.),
        v(0.5, 1., 0.),
        v(0.5, -1., 0.),
        v(0.5, 0., 1.),
    ];
    let t = tris(&p, &[0, 1, 2, 1, 0, 3, 0, 1, 4]).unwrap();
    assert_eq!(t.nonmanifold_edges.len(), 1);
    assert_eq!(t.edges[t.nonmanifold_edges[0] as usize], [0, 1]);
    assert_eq!(t.edge_face_counts[t.nonmanifold_edges[0] as usize], 3);
    assert_eq!(t.nonmanifold_vertices, vec![0, 1]);
}

#[test]
fn isolated_and_degenerate_elements_are_reported() {
    let p = [
        v(0., 0., 0.),
        v(1., 0., 0.),
        v(0., 1., 0.),
        v(2., 0., 0.),
        v(5., 5., 5.),
    ];
    // A good triangle, a repeated-vertex triangle, a 2-gon, a flat (collinear) triangle.
    let sizes = [3, 3, 2, 3];
    let indices = [0, 1, 2, 0, 0, 1, 1, 2, 0, 1, 3];
    let t = polys(&p, &sizes, &indices).unwrap();
    assert_eq!(t.degenerate_faces, vec![1, 2, 3]);
    assert_eq!(t.triangles, vec![[0, 1, 2]]);
    assert_eq!(t.isolated_vertices, vec![4]);
    // The flat triangle keeps its edges: 0-1 is used twice, 1-3 and 0-3 once.
    assert_eq!(t.edges, vec![[0, 1], [0, 2], [0, 3], [1, 2], [1, 3]]);
    assert_eq!(t.edge_face_counts, vec![2, 1, 1, 1, 1]);
    assert_eq!(t.summary().degenerate_face_count, 3);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let p = [v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.)];
    assert_eq!(
        tris(&p, &[0, 1, 3]).unwrap_err().kind,
        ErrorKind::IndexOutOfRange
    );
    assert_eq!(
        tris(&p, &[0, 1]).unwrap_err().kind,
        ErrorKind::CountMismatch
    );
    assert_eq!(
        polys(&p, &[4], &[0, 1, 2]).unwrap_err().kind,
        ErrorKind::CountMismatch
    );
    assert_eq!(
        polys(&p, &[u32::MAX, 4], &[0, 1, 2]).unwrap_err().kind,
        ErrorKind::CountMismatch
    );
    let nan = [v(0., f32::NAN, 0.), v(1., 0., 0.), v(0., 1., 0.)];
    assert_eq!(
        tris(&nan, &[0, 1, 2]).unwrap_err().kind,
        ErrorKind::NonFinite
    );
    let empty = tris(&[], &[]).unwrap();
    assert_eq!(empty.summary(), TopologySummary::default());
}
