//! Median time of `Deformer::evaluate` (collisions off) and of its stages on the 53k-vertex
//! MakeHuman at the fists pose (t = 9 s), on 1 thread, 2 threads and the global pool:
//! `cargo run --release --example stage_timing [ASSET.glb] [TIME] [RUNS]`.
//! A plain timing table for a quick check; the criterion benches are `benches/deformer.rs`.

use std::path::PathBuf;
use std::time::Instant;

use deltamush::Deformer;
use deltamush::gltf_import::{Character, GltfSource};
use deltamush::settings::Settings;
use deltamush::topology::{DEFAULT_WELD_TOLERANCE, FaceList};
use glam::Vec3;

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../shared/data/assets/MakeHuman_female_game_engine_subdiv1.glb")
    });
    let time: f64 = args
        .next()
        .map_or(9.0, |t| t.parse().expect("TIME in seconds"));
    let runs: usize = args.next().map_or(200, |r| r.parse().expect("RUNS"));
    let source = GltfSource::open(&path).expect("a glTF file");
    let character = Character::load_first(&source).expect("a skinned character");
    let animation = (!character.animations.is_empty()).then_some(0);
    let bones = character.bone_matrices_at(animation, time);
    let faces = FaceList {
        sizes: None,
        indices: &character.mesh.triangles,
    };
    println!(
        "{}: {} vertices, t = {time} s, medians of {runs} runs, ms",
        path.display(),
        character.mesh.positions.len()
    );
    println!("| threads | evaluate | skinning | smoothing + restore |");
    println!("|---|---|---|---|");
    for threads in [1, 2, 0] {
        let mut deformer =
            Deformer::new(&character.mesh.positions, faces, DEFAULT_WELD_TOLERANCE).unwrap();
        deformer.set_skin(character.to_skin().unwrap()).unwrap();
        let mut settings = Settings::default();
        settings.collisions.enabled = false;
        settings.thread_count = threads;
        deformer.bind(&settings).unwrap();
        let mut out = vec![Vec3::ZERO; character.mesh.positions.len()];
        let (mut total, mut skinning, mut smoothing) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..runs {
            let start = Instant::now();
            deformer.evaluate(&bones, &mut out).unwrap();
            total.push(start.elapsed().as_secs_f64() * 1e3);
            skinning.push(deformer.report().skinning_ms);
            smoothing.push(deformer.report().smoothing_ms);
        }
        let label = if threads == 0 {
            "all (global pool)".to_string()
        } else {
            threads.to_string()
        };
        println!(
            "| {label} | {:.2} | {:.2} | {:.2} |",
            median(total),
            median(skinning),
            median(smoothing)
        );
    }
}
