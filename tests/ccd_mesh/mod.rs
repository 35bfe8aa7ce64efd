//! Reads the whole-mesh frames of `shared/data/ccd-queries/simulation/<scene>/mesh/`: two
//! binary little-endian PLY frames (float64 xyz, `uint8` count + `int32` indices) and the
//! authors' candidate pairs with their ground truth. Shared by tests/broad_phase.rs,
//! tests/ccd_queries.rs and benches/sweep.rs.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use deltamush::ccd::broad::SweptMesh;
use glam::DVec3;

/// One simulation scene: the mesh at t = 0 and t = 1 and the marked pairs.
pub struct SceneFrames {
    /// Vertex positions at t = 0.
    pub start: Vec<DVec3>,
    /// Vertex positions at t = 1.
    pub end: Vec<DVec3>,
    /// Triangles (same in both frames).
    pub triangles: Vec<[u32; 3]>,
    /// `pairs_vf.csv`: `[v, f0, f1, f2]` and the ground truth.
    pub vertex_face: Vec<([u32; 4], bool)>,
    /// `pairs_ee.csv`: `[ea0, ea1, eb0, eb1]` and the ground truth.
    pub edge_edge: Vec<([u32; 4], bool)>,
}

impl SceneFrames {
    /// The motion from the first frame to the second, testing `edges` against each other.
    pub fn swept<'a>(&'a self, edges: &'a [[u32; 2]]) -> SweptMesh<'a> {
        SweptMesh {
            start: &self.start,
            end: &self.end,
            triangles: &self.triangles,
            edges,
            incidence: None,
            layout: None,
        }
    }
}

/// The shared data folder (beside the crate root).
pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data")
}

/// The two simulation scenes with mesh frames.
pub const SCENES: [&str; 2] = ["rod-twist", "armadillo-rollers"];

/// Loads scene `name` (e.g. "rod-twist").
pub fn load_scene(name: &str) -> SceneFrames {
    let dir = data_dir()
        .join("ccd-queries/simulation")
        .join(name)
        .join("mesh");
    let mut plys: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ply"))
        .collect();
    plys.sort_by_key(|p| {
        p.file_stem()
            .and_then(|s| s.to_str())
            .and_then(|s| s.parse::<u64>().ok())
    });
    assert_eq!(plys.len(), 2, "two frames in {}", dir.display());
    let (start, triangles) = read_ply(&plys[0]);
    let (end, triangles_end) = read_ply(&plys[1]);
    assert_eq!(triangles, triangles_end, "same faces in both frames");
    SceneFrames {
        start,
        end,
        triangles,
        vertex_face: read_pairs(&dir.join("pairs_vf.csv")),
        edge_edge: read_pairs(&dir.join("pairs_ee.csv")),
    }
}

/// Reads a binary little-endian PLY with double xyz vertices and triangle faces.
fn read_ply(path: &Path) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let marker = b"end_header\n";
    let body = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("PLY header")
        + marker.len();
    let header = std::str::from_utf8(&bytes[..body]).expect("ASCII header");
    assert!(
        header.contains("format binary_little_endian 1.0"),
        "{}: not a binary little-endian PLY",
        path.display()
    );
    let count = |element: &str| -> usize {
        header
            .lines()
            .find_map(|l| l.strip_prefix(&format!("element {element} ")))
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or_else(|| panic!("element {element} in {}", path.display()))
    };
    let (vertex_count, face_count) = (count("vertex"), count("face"));
    let f64_at = |o: usize| f64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let i32_at = |o: usize| i32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let positions = (0..vertex_count)
        .map(|i| {
            let o = body + 24 * i;
            DVec3::new(f64_at(o), f64_at(o + 8), f64_at(o + 16))
        })
        .collect();
    let faces_at = body + 24 * vertex_count;
    let triangles = (0..face_count)
        .map(|i| {
            let o = faces_at + 13 * i;
            assert_eq!(bytes[o], 3, "triangle faces only");
            [0, 1, 2].map(|k| i32_at(o + 1 + 4 * k) as u32)
        })
        .collect();
    (positions, triangles)
}

/// Reads `pairs_{vf,ee}.csv`: four vertex ids and the ground truth per line after a header.
fn read_pairs(path: &Path) -> Vec<([u32; 4], bool)> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<u32> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            ([v[0], v[1], v[2], v[3]], v[4] == 1)
        })
        .collect()
}
