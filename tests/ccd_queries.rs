//! The narrow phase on every query of `../shared/data/ccd-queries` (36,415 with exact ground
//! truth): zero false negatives, times of impact never later than the exact ones, and the
//! mesh-level pairs rebuilt from the PLY frames.

mod ccd_mesh;
mod common_ccd;

use common_ccd::{
    Query, QueryFile, all_query_files, data_dir, read_queries, read_toi_hi, toi_file_for,
};
use deltamush::ccd::narrow::{CcdOptions, CcdResult, Primitive, edge_edge_ccd, vertex_face_ccd};
use glam::DVec3;
use rayon::prelude::*;

/// The options of the reference figures: ms = 0, tolerance 1e-6, cap 1e6.
fn reference_options() -> CcdOptions {
    CcdOptions::default()
}

/// The mesh-level check repeats the simulation queries, so it caps the search at 10^4 boxes:
/// the cap can only turn an answer into a hit, it cannot hide a missed contact.
fn mesh_options() -> CcdOptions {
    CcdOptions {
        max_iterations: 10_000,
        ..reference_options()
    }
}

fn run(q: &Query, options: &CcdOptions) -> CcdResult {
    match q.primitive {
        Primitive::VertexFace => vertex_face_ccd(q.start, q.end, options),
        Primitive::EdgeEdge => edge_edge_ccd(q.start, q.end, options),
    }
}

/// Answers of every query of a file, in parallel.
fn answers(file: &QueryFile, options: &CcdOptions) -> Vec<CcdResult> {
    file.queries.par_iter().map(|q| run(q, options)).collect()
}

#[test]
fn every_shared_query_has_zero_false_negatives_and_an_early_toi() {
    let files = all_query_files();
    let total: usize = files.iter().map(|f| f.queries.len()).sum();
    assert_eq!(total, 36_415, "the data set changed");
    let options = reference_options();
    let (mut false_negatives, mut false_positives, mut late) = (Vec::new(), 0, Vec::new());
    println!(
        "{:<52} {:<14} {:>7} {:>5}",
        "folder", "file", "queries", "FP"
    );
    for file in &files {
        let results = answers(file, &options);
        let toi_hi = toi_file_for(&file.path).map(|p| read_toi_hi(&p));
        if let Some(hi) = &toi_hi {
            assert_eq!(hi.len(), file.queries.len(), "{}", file.path.display());
        }
        let mut fp = 0;
        for (i, (q, r)) in file.queries.iter().zip(&results).enumerate() {
            assert!(!r.hit || r.toi <= options.t_max, "toi after t_max");
            match (q.truth, r.hit) {
                (true, false) => false_negatives.push(format!("{} #{i}", file.folder)),
                (false, true) => fp += 1,
                _ => {}
            }
            if let Some(hi) = &toi_hi
                && q.truth
                && r.hit
                && r.toi > hi[i]
            {
                late.push(format!("{} #{i}: {} > {}", file.folder, r.toi, hi[i]));
            }
        }
        let name = common_ccd::file_name(&file.path);
        println!(
            "{:<52} {name:<14} {:>7} {:>5}",
            file.folder,
            file.queries.len(),
            fp
        );
        false_positives += fp;
    }
    println!("false positives: {false_positives} of {total}");
    assert!(
        false_negatives.is_empty(),
        "false negatives: {false_negatives:?}"
    );
    assert!(
        late.is_empty(),
        "times of impact later than the exact ones: {late:?}"
    );
}

#[test]
fn toi_files_cover_the_documented_simulation_queries() {
    let with_toi: Vec<_> = all_query_files()
        .into_iter()
        .filter(|f| toi_file_for(&f.path).is_some())
        .map(|f| f.folder)
        .collect();
    assert_eq!(
        with_toi,
        [
            "simulation/armadillo-rollers/vertex-face",
            "simulation/rod-twist/vertex-face",
            "simulation/rod-twist/edge-edge"
        ]
    );
}

/// Rebuilds every pair of `pairs_<kind>.csv` from the two PLY frames of a scene, checks it is
/// bit-identical to the query file, and checks every pair marked 1 is reported.
fn check_mesh_scene(scene: &str, step: u32) {
    let dir = data_dir().join("simulation").join(scene);
    let frames = ccd_mesh::load_scene(scene);
    let (x0, x1) = (&frames.start, &frames.end);
    assert_eq!(x0.len(), x1.len());
    for (kind, primitive, tag, pairs) in [
        (
            "vertex-face",
            Primitive::VertexFace,
            "vf",
            &frames.vertex_face,
        ),
        ("edge-edge", Primitive::EdgeEdge, "ee", &frames.edge_edge),
    ] {
        let file = dir.join(kind).join(format!("{step}{tag}.csv"));
        let expected = read_queries(&file, primitive);
        assert_eq!(pairs.len(), expected.len(), "{scene} {kind}");
        let missed: Vec<usize> = pairs
            .par_iter()
            .zip(&expected)
            .enumerate()
            .filter_map(|(i, ((ids, truth), e))| {
                let pick = |x: &[DVec3]| ids.map(|k| x[k as usize]);
                let q = Query {
                    primitive,
                    start: pick(x0),
                    end: pick(x1),
                    truth: *truth,
                };
                assert_eq!(q, *e, "{scene} {kind} pair {i} differs from its query");
                (q.truth && !run(&q, &mesh_options()).hit).then_some(i)
            })
            .collect();
        assert!(missed.is_empty(), "{scene} {kind}: missed pairs {missed:?}");
        let positives = pairs.iter().filter(|p| p.1).count();
        println!(
            "{scene} {kind}: {} pairs, all {positives} contacts reported",
            pairs.len()
        );
    }
}

#[test]
fn mesh_pairs_of_rod_twist_are_reported_by_the_narrow_phase() {
    check_mesh_scene("rod-twist", 3036);
}

#[test]
fn mesh_pairs_of_armadillo_rollers_are_reported_by_the_narrow_phase() {
    check_mesh_scene("armadillo-rollers", 326);
}
