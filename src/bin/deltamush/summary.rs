//! The short table printed at the end of a bake.

use crate::evaluate::Frame;

/// Median of `values` (0 when empty).
fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let mid = values.len() / 2;
    if values.len() % 2 == 1 {
        values[mid]
    } else {
        0.5 * (values[mid - 1] + values[mid])
    }
}

/// One row of the table: a stage's total, worst frame, and frames with new pairs.
fn row(label: &str, counts: impl Iterator<Item = usize> + Clone, rest: usize) -> String {
    let total: usize = counts.clone().sum();
    let worst = counts.clone().max().unwrap_or(0);
    let above_rest = counts.filter(|&c| c > rest).count();
    format!("  {label:<12} {total:>12} {worst:>12} {above_rest:>18}")
}

/// Bakes with at most this many frames get a row per frame.
const FRAME_ROWS: usize = 20;

/// One row per frame: time, pairs per stage, new pairs, events, deformer time.
fn frame_rows(frames: &[Frame]) -> Vec<String> {
    let mut lines = vec![format!(
        "  {:>8} {:>9} {:>10} {:>7} {:>9} {:>7} {:>9}",
        "time s", "skinning", "delta mush", "result", "new pairs", "events", "ms"
    )];
    for f in frames {
        let c = f.counts;
        lines.push(format!(
            "  {:>8.3} {:>9} {:>10} {:>7} {:>9} {:>7} {:>9.1}",
            f.time,
            c.skinning,
            c.delta_mush,
            c.result,
            c.result_new,
            f.report.event_count,
            f.milliseconds
        ));
    }
    lines
}

/// The summary of `frames` (rest intersections `rest`) as lines of text: a row per frame for
/// short bakes, then totals per stage.
pub fn table(frames: &[Frame], rest: usize) -> String {
    let mut lines = if frames.len() <= FRAME_ROWS {
        frame_rows(frames)
    } else {
        Vec::new()
    };
    lines.push(format!(
        "  {:<12} {:>12} {:>12} {:>18}",
        "stage", "pairs (sum)", "worst frame", "frames above rest"
    ));
    let counts = || frames.iter().map(|f| f.counts);
    lines.push(row("skinning", counts().map(|c| c.skinning), rest));
    lines.push(row("delta mush", counts().map(|c| c.delta_mush), rest));
    lines.push(row("result", counts().map(|c| c.result), rest));
    let events: u64 = frames.iter().map(|f| f.report.event_count).sum();
    let mut ms: Vec<f64> = frames.iter().map(|f| f.milliseconds).collect();
    let max_ms = ms.iter().copied().fold(0.0, f64::max);
    let median_ms = median(&mut ms);
    let new: usize = frames.iter().map(|f| f.counts.result_new).sum();
    lines.push(format!(
        "  {} frames; the rest pose has {rest} intersecting pairs; result pairs not in it: {new} (sum over frames)",
        frames.len()
    ));
    lines.push(format!(
        "  collision events: {events}; deformer time per frame: median {median_ms:.1} ms, max {max_ms:.1} ms"
    ));
    lines.join("\n")
}
