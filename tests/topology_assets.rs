//! Welding and adjacency on the real characters: the weld finds the seams (the unique
//! position counts of the assets' README), and the adjacency is consistent.

mod common;

use common::{ASSETS, load_glb};
use deltamush::topology::{DEFAULT_WELD_TOLERANCE, FaceList, Topology, bbox_diagonal};

/// (asset, input vertices, unique positions) from `shared/data/assets/README.md`.
const WELD_COUNTS: [(&str, usize, usize); 6] = [
    ("huesitos.glb", 128, 62),
    ("Fox.glb", 1728, 290),
    ("CesiumMan.glb", 3273, 2338),
    ("BCN_Epileptic.glb", 3014, 2632),
    ("MakeHuman_female_game_engine.glb", 13380, 13380),
    ("MakeHuman_female_game_engine_subdiv1.glb", 53514, 53514),
];

fn topology(name: &str) -> (common::Character, Topology) {
    let c = load_glb(name);
    let faces = FaceList {
        sizes: None,
        indices: &c.indices,
    };
    let t = Topology::build(&c.positions, faces, DEFAULT_WELD_TOLERANCE).unwrap();
    (c, t)
}

#[test]
fn welding_finds_the_seams() {
    for (name, inputs, unique) in WELD_COUNTS {
        let (c, t) = topology(name);
        assert_eq!(c.positions.len(), inputs, "{name}");
        assert_eq!(t.vertex_count(), unique, "{name}");
        let tolerance = DEFAULT_WELD_TOLERANCE * bbox_diagonal(&c.positions);
        for (i, &w) in t.weld_map.iter().enumerate() {
            let rep = t.representatives[w as usize] as usize;
            assert!(rep <= i);
            assert!(c.positions[i].distance(c.positions[rep]) <= tolerance);
        }
    }
}

#[test]
fn adjacency_is_symmetric_and_counts_add_up() {
    for name in ASSETS {
        let (c, t) = topology(name);
        let s = t.summary();
        assert_eq!(s.face_count, c.indices.len() / 3);
        assert_eq!(t.neighbor_indices.len(), 2 * s.edge_count);
        for v in 0..t.vertex_count() as u32 {
            for &n in t.neighbors(v) {
                assert!(t.neighbors(n).binary_search(&v).is_ok(), "{name}: {v}-{n}");
            }
        }
        // Every edge use is one side of one triangle: sum of face counts = 3 * triangles used.
        let uses: u32 = t.edge_face_counts.iter().sum();
        let connected = (0..s.face_count)
            .filter(|&f| t.is_face_connected(f))
            .count();
        assert_eq!(uses as usize, 3 * connected, "{name}");
        let boundary_loop_vertices: usize = t.boundary_loops.iter().map(Vec::len).sum();
        assert!(
            boundary_loop_vertices >= s.boundary_edge_count.min(1),
            "{name}"
        );
        // The closed characters are single genus-0 surfaces: V - E + F = 2.
        if s.boundary_edge_count == 0 {
            let euler = s.vertex_count as i64 - s.edge_count as i64 + s.face_count as i64;
            assert_eq!(euler, 2, "{name}: {s:?}");
        }
        eprintln!("{name}: {s:?}");
    }
}
