//! What a larger minimum separation costs, and what following it with the CCD tolerance
//! saves: the resolver on the random sheet stacks of `tests/sweep_resolver.rs` (the same
//! seed), at each separation with the default tolerance (0: follow the separation) and with a
//! fixed one. Prints a markdown table of medians over `DM_BENCH_RUNS` runs (default 3) of the
//! whole set, and each row's ratio to the default settings' median of the same run.
//!
//! `cargo bench --bench separation` (`DM_BENCH_SCENES=100` stacks, `DM_BENCH_SEPARATIONS=1e-3,1e-2,3e-2`,
//! `DM_BENCH_FIXED_TOLERANCE=1e-4` to change). Not criterion: one row takes seconds.

mod bench_env;
#[path = "../tests/sheet_scenes/mod.rs"]
mod sheet_scenes;
#[path = "../tests/test_rng/mod.rs"]
mod test_rng;

use std::time::Instant;

use deltamush::deformer::EvaluationReport;
use deltamush::intersections::find_self_intersections;
use deltamush::settings::CollisionSettings;
use deltamush::sweep::CollisionResolver;
use deltamush::topology::Topology;
use glam::Vec3;

/// One pass over every stack: wall time (ms), events, and intersecting pairs left (must be 0).
fn resolve_all(
    scenes: &[(Topology, Vec<Vec3>, Vec<Vec3>)],
    settings: &CollisionSettings,
) -> (f64, u64, usize) {
    let clock = Instant::now();
    let (mut events, mut left) = (0, 0);
    for (topology, rest, full) in scenes {
        let mut resolver = CollisionResolver::new(topology, settings).expect("resolver");
        let mut positions = full.clone();
        let mut report = EvaluationReport::default();
        resolver.resolve(topology, rest, &mut positions, &mut report);
        events += report.event_count;
        left += find_self_intersections(topology, &positions).len();
    }
    (clock.elapsed().as_secs_f64() * 1e3, events, left)
}

fn main() {
    let scenes: Vec<_> =
        sheet_scenes::random_stacks(bench_env::number("DM_BENCH_SCENES", 100)).collect();
    let runs: usize = bench_env::number("DM_BENCH_RUNS", 3);
    let separations: Vec<f32> = bench_env::list("DM_BENCH_SEPARATIONS", "1e-3,1e-2,3e-2");
    let fixed: f64 = bench_env::number("DM_BENCH_FIXED_TOLERANCE", 1e-4);
    let mut rows = vec![CollisionSettings::default()];
    for &separation in &separations {
        for tolerance in [0.0, fixed] {
            rows.push(CollisionSettings {
                min_separation: separation,
                ccd_tolerance: tolerance,
                ..CollisionSettings::default()
            });
        }
    }
    let mut times = vec![Vec::new(); rows.len()];
    let mut counts = vec![(0, 0); rows.len()];
    for _ in 0..runs {
        // Rows alternate within a run, so a slow spell of the machine touches them alike.
        for (row, settings) in rows.iter().enumerate() {
            let (ms, events, left) = resolve_all(&scenes, settings);
            times[row].push(ms);
            counts[row] = (events, left);
        }
    }
    println!(
        "{} stacks, {runs} runs, {} threads",
        scenes.len(),
        rayon::current_num_threads()
    );
    println!(
        "| min_separation | ccd_tolerance | tolerance in use | events | pairs left | median ms | x default |"
    );
    println!("|---|---|---|---|---|---|---|");
    let baseline = bench_env::median(times[0].clone());
    for (row, settings) in rows.iter().enumerate() {
        let median = bench_env::median(times[row].clone());
        let (events, left) = counts[row];
        println!(
            "| {:e} | {} | {:.1e} | {events} | {left} | {median:.0} | {:.1} |",
            settings.min_separation,
            if settings.ccd_tolerance == 0.0 {
                "0 (follow)".to_string()
            } else {
                format!("{:e}", settings.ccd_tolerance)
            },
            settings.ccd_tolerance_fraction(),
            median / baseline
        );
    }
}
