//! The resolver on the real characters over their animations (the manifest's sample
//! times): per frame, intersecting face pairs of plain skinning, plain Delta Mush, the mush
//! and ours. Ours must add no pair beyond those of the rest mesh and the mush on every frame
//! (so none beyond the rest mesh's where the mush adds none); frames whose mush already
//! intersects are printed, not hidden.
//!
//! The 53k-vertex MakeHuman runs here too (about half a second under the test profile's
//! optimisation; its worst poses are also in `benches/sweep_frames.rs`).
//! Print the table: `cargo test --release --test sweep_characters -- --nocapture --test-threads 1`.
#![cfg(feature = "cli")]

mod character_rig;

use character_rig::{manifest_lbs_pairs, manifest_samples, rig};
use deltamush::settings::Settings;

/// Runs every sampled frame of `file`, prints a table row per frame and checks the guarantee.
fn check_character(file: &str) {
    let mut rig = rig(file, &Settings::default());
    let samples = manifest_samples(file, &rig.character);
    assert!(!samples.is_empty(), "{file}: manifest sample times");
    println!(
        "\n{file}: {} welded vertices, {} rest pairs (excluded from resolution)",
        rig.ours.topology().vertex_count(),
        rig.rest_pairs.len()
    );
    println!(
        "| animation | t | LBS (manifest) | LBS | DM | mush (new) | ours (new) | events | frozen | mush contacts | eval ms | collision ms | max dist | mean dist |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut clean_frames = 0;
    for (animation, name, time) in samples {
        let f = rig.frame(animation, time);
        let listed = manifest_lbs_pairs(file, &name, time).map_or("-".into(), |n| n.to_string());
        println!(
            "| {name} | {time} | {listed} | {} | {} | {} ({}) | {} ({}) | {} | {} | {} | {:.1} | {:.1} | {:.2e} | {:.2e} |",
            f.skinning,
            f.delta_mush,
            f.mush,
            f.mush_new,
            f.ours,
            f.ours_new,
            f.events,
            f.frozen,
            f.mush_contacts,
            f.evaluate_ms,
            f.collision_ms,
            f.max_distance,
            f.mean_distance
        );
        if f.mush_new == 0 {
            clean_frames += 1;
            assert_eq!(
                f.ours_new, 0,
                "{file} {name} t={time}: the mush adds no pair, ours must not either"
            );
        }
        assert_eq!(
            f.ours_beyond, 0,
            "{file} {name} t={time}: ours has pairs in neither the rest mesh nor the mush"
        );
        assert!(f.min_scale >= 0.0 && f.min_scale <= 1.0);
    }
    println!("{file}: {clean_frames} frames with a clean mush");
}

#[test]
fn huesitos() {
    check_character("huesitos.glb");
}

#[test]
fn fox() {
    check_character("Fox.glb");
}

#[test]
fn cesium_man() {
    check_character("CesiumMan.glb");
}

#[test]
fn bcn_epileptic() {
    check_character("BCN_Epileptic.glb");
}

#[test]
fn makehuman() {
    check_character("MakeHuman_female_game_engine.glb");
}

#[test]
fn makehuman_subdiv1() {
    check_character("MakeHuman_female_game_engine_subdiv1.glb");
}

/// Delta scales between consecutive frames at 30 fps through the fold of huesitos.
#[test]
fn delta_scales_change_smoothly_between_frames() {
    let mut rig = rig("huesitos.glb", &Settings::default());
    let (max, mean) = rig.scale_flicker(0, 0.3, 0.9, 30.0);
    println!("huesitos 0.3..0.9 s at 30 fps: delta-scale change max {max:.3}, mean {mean:.4}");
    assert!(mean < 0.1, "mean change {mean}");
}

/// The resolved result does not depend on the thread count: the broad phase's parallel
/// traversal may find candidates in any order, and events at equal times are taken in a
/// canonical one (MakeHuman's fists, hundreds of events).
#[test]
fn resolution_is_the_same_on_one_two_and_eight_threads() {
    // The fists (two independent groups, whose event loops run side by side) and the hug (one
    // group, whose loop shares its replanning with the other threads; from 8 threads it also
    // plans coming-up bounds in parallel batches: 28 batches of 64 here, counted once).
    const THREADS: [u32; 3] = [1, 2, 8];
    for time in [9.0, 7.0] {
        let results: Vec<(Vec<glam::Vec3>, u64)> = THREADS
            .into_iter()
            .map(|threads| {
                let settings = Settings {
                    thread_count: threads,
                    ..Settings::default()
                };
                let mut rig = rig("MakeHuman_female_game_engine.glb", &settings);
                let bones = rig.bones(0, time);
                rig.evaluate_ours(&bones);
                (
                    rig.ours.welded_positions().to_vec(),
                    rig.ours.report().event_count,
                )
            })
            .collect();
        assert!(results[0].1 > 100, "t = {time}: {} events", results[0].1);
        for (threads, result) in THREADS.iter().zip(&results).skip(1) {
            assert_eq!(results[0].1, result.1, "t = {time}, {threads} threads");
            assert!(
                results[0].0 == result.0,
                "t = {time}: positions differ between 1 and {threads} threads"
            );
        }
    }
}
