//! Readers for the shared CCD ground truth (`../shared/data/ccd-queries`, see its README):
//! the rational query files, the TOI files, the PLY frames and the mesh pair lists.
//! Shared by the CCD tests, the CCD benchmark and the throughput example.
#![allow(dead_code)]

use std::fs;
use std::path::{Path, PathBuf};

use deltamush::ccd::narrow::Primitive;
use glam::DVec3;

/// One query with its exact ground truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Query {
    /// Vertex-face or edge-edge.
    pub primitive: Primitive,
    /// The 4 points at t = 0.
    pub start: [DVec3; 4],
    /// The 4 points at t = 1.
    pub end: [DVec3; 4],
    /// Whether the elements touch at some t in [0, 1] (exact arithmetic).
    pub truth: bool,
}

/// One query file with its queries and where it lives.
#[derive(Clone, Debug)]
pub struct QueryFile {
    /// `handcrafted/<scene>/<kind>` or `simulation/<scene>/<kind>`.
    pub folder: String,
    /// The file.
    pub path: PathBuf,
    /// Its queries in file order.
    pub queries: Vec<Query>,
}

/// `ccd-queries/` beside the crate (`<crate>/../shared/data/ccd-queries`).
pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ccd-queries")
}

/// The exact f64 value of `num / den` where `den` is a power of two (up to 2^112).
pub fn parse_rational(num: &str, den: &str) -> f64 {
    let n: i64 = num
        .parse()
        .unwrap_or_else(|_| panic!("bad numerator {num}"));
    let d: u128 = den
        .parse()
        .unwrap_or_else(|_| panic!("bad denominator {den}"));
    assert!(
        d.is_power_of_two(),
        "denominator {den} is not a power of two"
    );
    assert!(
        n.unsigned_abs() < 1 << 53,
        "numerator {num} has more than 53 bits"
    );
    let k = d.trailing_zeros() as u64;
    // 2^-k exactly, from its bits (k <= 112 keeps it normal).
    n as f64 * f64::from_bits((1023 - k) << 52)
}

/// Reads a query file (8 lines of 7 integers per query).
pub fn read_queries(path: &Path, primitive: Primitive) -> Vec<Query> {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<(DVec3, bool)> = text
        .lines()
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(parse_row)
        .collect();
    assert_eq!(
        rows.len() % 8,
        0,
        "{}: not 8 lines per query",
        path.display()
    );
    rows.chunks_exact(8)
        .map(|q| {
            assert!(q.iter().all(|r| r.1 == q[0].1), "mixed ground truth");
            Query {
                primitive,
                start: std::array::from_fn(|k| q[k].0),
                end: std::array::from_fn(|k| q[4 + k].0),
                truth: q[0].1,
            }
        })
        .collect()
}

/// One line `x_num,x_den,y_num,y_den,z_num,z_den,truth`.
fn parse_row(line: &str) -> (DVec3, bool) {
    let f: Vec<&str> = line.trim().split(',').collect();
    assert_eq!(f.len(), 7, "bad line {line}");
    let p = DVec3::new(
        parse_rational(f[0], f[1]),
        parse_rational(f[2], f[3]),
        parse_rational(f[4], f[5]),
    );
    (p, f[6] == "1")
}

/// Every query file under `ccd-queries/`, sorted by path.
pub fn all_query_files() -> Vec<QueryFile> {
    let mut files = Vec::new();
    for set in ["handcrafted", "simulation"] {
        for scene in sorted_dir(&data_dir().join(set)) {
            for (kind, primitive) in [
                ("vertex-face", Primitive::VertexFace),
                ("edge-edge", Primitive::EdgeEdge),
            ] {
                let dir = scene.join(kind);
                if !dir.is_dir() {
                    continue;
                }
                let folder = format!("{set}/{}/{kind}", file_name(&scene));
                for path in sorted_dir(&dir) {
                    let queries = read_queries(&path, primitive);
                    files.push(QueryFile {
                        folder: folder.clone(),
                        path,
                        queries,
                    });
                }
            }
        }
    }
    files
}

/// The queries of `files` grouped by folder, in path order.
pub fn by_folder(files: Vec<QueryFile>) -> Vec<(String, Vec<Query>)> {
    let mut groups: Vec<(String, Vec<Query>)> = Vec::new();
    for f in files {
        match groups.last_mut() {
            Some((name, qs)) if *name == f.folder => qs.extend(f.queries),
            _ => groups.push((f.folder, f.queries)),
        }
    }
    groups
}

/// The entries of a directory, sorted.
fn sorted_dir(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

/// The last component of a path as a string.
pub fn file_name(p: &Path) -> String {
    p.file_name().unwrap().to_string_lossy().into_owned()
}

/// `toi_hi` of every query of a TOI file (`inf` for non-colliding ones), in query order.
pub fn read_toi_hi(path: &Path) -> Vec<f64> {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            f[3].parse::<f64>()
                .unwrap_or_else(|_| panic!("bad toi_hi in {l}"))
        })
        .collect()
}

/// The TOI file of a simulation query file, if the data set has one.
pub fn toi_file_for(query_file: &Path) -> Option<PathBuf> {
    let scene = query_file.parent()?.parent()?;
    let stem = query_file.file_stem()?.to_string_lossy().into_owned();
    let toi = scene.join("toi").join(format!("{stem}_toi.csv"));
    toi.is_file().then_some(toi)
}
