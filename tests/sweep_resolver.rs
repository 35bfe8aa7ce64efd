//! The resolver on synthetic motions whose answer is known: a sheet pushed through another,
//! a sheet moving with one that an obstacle stops, random stacks of lifted sheets, a motion
//! with no contact, a mush that already intersects, a rest mesh with an overlap, and a
//! region-of-interest mask.

use deltamush::ccd::broad::{SweptMesh, triangle_edges};
use deltamush::deformer::EvaluationReport;
use deltamush::intersections::find_self_intersections;
use deltamush::settings::CollisionSettings;
use deltamush::sweep::pairs::{Pair, candidate_pairs};
use deltamush::sweep::{CollisionKind, CollisionResolver};
use deltamush::topology::Topology;
use glam::{DVec3, Vec3};

mod sheet_scenes;
mod test_rng;
use sheet_scenes::{random_stacks, sheet, topology_of};

/// Two sheets: A at z = 0 and B at `z_b`, slightly smaller and offset so no vertex of one
/// lies exactly above an edge of the other.
fn two_sheets(z_b: f32) -> (Vec<Vec3>, Vec<u32>, usize) {
    let (mut points, mut indices) = sheet(8, 0.0, 0);
    let count_a = points.len();
    let (b, b_indices) = sheet(6, z_b, count_a as u32);
    points.extend(
        b.iter()
            .map(|p| Vec3::new(p.x * 0.7 + 0.13, p.y * 0.7 + 0.11, p.z)),
    );
    indices.extend(b_indices);
    (points, indices, count_a)
}

/// Moves sheet B (vertices from `count_a`) by `dz`.
fn moved(points: &[Vec3], count_a: usize, dz: f32) -> Vec<Vec3> {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| if i >= count_a { *p + Vec3::Z * dz } else { *p })
        .collect()
}

fn resolve(
    topology: &Topology,
    settings: &CollisionSettings,
    mush: &[Vec3],
    full: &[Vec3],
) -> (Vec<Vec3>, EvaluationReport, CollisionResolver) {
    let mut resolver = CollisionResolver::new(topology, settings).expect("resolver");
    let mut positions = full.to_vec();
    let mut report = EvaluationReport::default();
    resolver.resolve(topology, mush, &mut positions, &mut report);
    (positions, report, resolver)
}

/// Two sheets 0.5 apart whose second's left side is pushed through the first while its
/// right side stays above: topology, rest (= mush), full result, first sheet's vertex count.
fn bent_sheets() -> (Topology, Vec<Vec3>, Vec<Vec3>, usize) {
    let (rest, indices, count_a) = two_sheets(0.5);
    let topology = topology_of(&rest, &indices);
    let full: Vec<Vec3> = (0..rest.len())
        .map(|i| {
            let p = rest[i];
            if i >= count_a {
                Vec3::new(p.x, p.y, -0.3 + 1.2 * (p.x - 0.48))
            } else {
                p
            }
        })
        .collect();
    (topology, rest, full, count_a)
}

#[test]
fn a_sheet_pushed_through_another_stops_above_it() {
    let (topology, rest, full, count_a) = bent_sheets();
    assert!(
        !find_self_intersections(&topology, &full).is_empty(),
        "the unresolved motion intersects"
    );
    let settings = CollisionSettings::default();
    let (out, report, resolver) = resolve(&topology, &settings, &rest, &full);
    assert!(
        find_self_intersections(&topology, &out).is_empty(),
        "resolved result is free"
    );
    assert!(report.event_count > 0 && report.frozen_vertex_count > 0);
    // The leftmost B vertices (x = 0.13) travel from z = 0.5 to z = -0.72 and stop at about
    // 0.5 / 1.22 of the way.
    assert!(
        report.min_delta_scale < 0.45 && report.min_delta_scale > 0.3,
        "{report:?}"
    );
    // Every B vertex stays above A, with (about) the minimum separation kept.
    let diagonal = 2f32.sqrt() * (1.0f32 + 0.25).sqrt();
    let gap = settings.min_separation * diagonal;
    for (i, p) in out.iter().enumerate().skip(count_a) {
        assert!(
            p.z >= gap * 0.5 && p.z <= 0.5,
            "vertex {i} at {p}: gap {gap}"
        );
    }
    // Sheet A does not move (its motion is empty).
    assert_eq!(&out[..count_a], &rest[..count_a]);
    let scales = resolver.delta_scales();
    assert_eq!(scales.len(), topology.vertex_count());
    let left: Vec<usize> = (count_a..rest.len()).filter(|&i| rest[i].x < 0.5).collect();
    assert!(left.len() > 10);
    for i in left {
        assert!(scales[i] < 0.75, "vertex {i}: scale {}", scales[i]);
    }
    let events = resolver.collisions();
    assert!(!events.is_empty());
    let main = &events[..report.event_count as usize];
    assert!(
        main.windows(2).all(|w| w[0].time <= w[1].time),
        "events in time order"
    );
}

#[test]
fn a_larger_separation_is_kept_within_one_to_two_separations() {
    // A small sheet tilted down through a larger one, every vertex of it within the focus of
    // the new intersections. With the default tolerance (0: follow the separation) a time of
    // impact is early by at most about one separation, so the lowest vertex of the small
    // sheet stops between one and about two separations above the other, at every
    // separation.
    let (mut rest, mut indices) = sheet(8, 0.0, 0);
    let count_a = rest.len();
    let (b, b_indices) = sheet(3, 0.2, count_a as u32);
    rest.extend(
        b.iter()
            .map(|p| Vec3::new(0.31 + 0.3 * p.x, 0.33 + 0.3 * p.y, p.z)),
    );
    indices.extend(b_indices);
    let topology = topology_of(&rest, &indices);
    let full: Vec<Vec3> = (0..rest.len())
        .map(|i| match rest[i] {
            p if i >= count_a => Vec3::new(p.x, p.y, -0.1 + 0.6 * (p.x - 0.31)),
            p => p,
        })
        .collect();
    assert!(!find_self_intersections(&topology, &full).is_empty());
    let diagonal = (2.0f32 + 0.2 * 0.2).sqrt();
    for separation in [1e-4, 1e-3, 1e-2, 3e-2] {
        let settings = CollisionSettings {
            min_separation: separation,
            ..CollisionSettings::default()
        };
        assert_eq!(
            settings.ccd_tolerance_fraction(),
            f64::from(separation).max(1e-4)
        );
        let (out, report, _) = resolve(&topology, &settings, &rest, &full);
        assert!(
            find_self_intersections(&topology, &out).is_empty(),
            "separation {separation}"
        );
        assert!(report.event_count > 0, "separation {separation}");
        let lowest = out[count_a..]
            .iter()
            .map(|p| p.z)
            .fold(f32::INFINITY, f32::min);
        let gap = separation * diagonal;
        assert!(
            lowest >= gap * 0.999 && lowest <= gap * 2.05,
            "separation {separation}: the lowest vertex of B at z = {lowest}, gap {gap}"
        );
    }
}

/// Three sheets: a static obstacle at z = 0.5 (shifted a little), a sheet at z = 0 whose
/// left side is lifted through it, and a second sheet 0.15 below the first, lifted by the
/// same field, so that the two move together until the first is stopped. Topology, rest
/// (= mush), full result.
fn a_sheet_lifted_with_another_into_an_obstacle() -> (Topology, Vec<Vec3>, Vec<Vec3>) {
    let lift = |x: f32| 0.9 - 0.6 * x;
    let (mut rest, mut indices) = sheet(8, 0.5, 0);
    for p in &mut rest {
        *p = Vec3::new(p.x * 0.9 + 0.05, p.y * 0.9 + 0.04, p.z);
    }
    let obstacle = rest.len();
    for (z, n, scale, shift) in [(0.0, 8, 1.0, 0.0), (-0.15, 7, 0.8, 0.09)] {
        let (points, more) = sheet(n, z, rest.len() as u32);
        rest.extend(
            points
                .iter()
                .map(|p| Vec3::new(p.x * scale + shift, p.y * scale + shift * 0.7, p.z)),
        );
        indices.extend(more);
    }
    let topology = topology_of(&rest, &indices);
    let full = (0..rest.len())
        .map(|i| {
            let p = rest[i];
            if i < obstacle {
                p
            } else {
                p + Vec3::Z * lift(p.x)
            }
        })
        .collect();
    (topology, rest, full)
}

#[test]
fn a_sheet_moving_with_a_stopped_one_stops_too() {
    // The lower sheet's vertex-face and edge-edge pairs with the upper sheet move together
    // (no relative travel) until the obstacle stops the upper sheet; the lower one must then
    // stop under it rather than pass through it.
    let (topology, rest, full) = a_sheet_lifted_with_another_into_an_obstacle();
    assert!(find_self_intersections(&topology, &rest).is_empty());
    assert!(!find_self_intersections(&topology, &full).is_empty());
    let (out, report, _) = resolve(&topology, &CollisionSettings::default(), &rest, &full);
    assert!(report.event_count > 0, "{report:?}");
    let left = find_self_intersections(&topology, &out);
    assert!(
        left.is_empty(),
        "{} face pairs intersect: {left:?}",
        left.len()
    );
}

#[test]
fn random_stacks_of_lifted_sheets_resolve_without_intersections() {
    // The resolver's promise on motions nobody designed: from a mush without intersections,
    // the result has none, however the sheets' stops interleave.
    let (mut resolved, mut events) = (0, 0);
    let (mut refocused, mut widened) = (0, 0);
    for (scene, (topology, rest, full)) in random_stacks(70).enumerate() {
        assert!(
            find_self_intersections(&topology, &rest).is_empty(),
            "scene {scene}"
        );
        let (out, report, resolver) =
            resolve(&topology, &CollisionSettings::default(), &rest, &full);
        let left = find_self_intersections(&topology, &out);
        assert!(
            left.is_empty(),
            "scene {scene}: {} pairs intersect",
            left.len()
        );
        if !find_self_intersections(&topology, &full).is_empty() {
            resolved += 1;
            events += report.event_count;
        }
        refocused += resolver.timings().refocused as usize;
        widened += resolver.timings().widened as usize;
    }
    // Most scenes need resolving, with events to show for it, and the resolution's second
    // and third sweeps (on a grown focus, everywhere) have their turn (the first to need the
    // third is scene 69).
    assert!(
        resolved >= 15 && events > 100,
        "{resolved} scenes, {events} events"
    );
    // The grown focus is enough for most of the stacks that need it (15 of 16).
    assert!(
        widened > 0 && refocused > 2 * widened,
        "{refocused} refocused, {widened} widened"
    );
}

#[test]
fn the_quality_passes_alone_or_together_keep_the_result_free_and_only_lower_scales() {
    let (topology, rest, full, _) = bent_sheets();
    let run = |scale_iterations, tangential_iterations| {
        let settings = CollisionSettings {
            scale_smoothing_iterations: scale_iterations,
            tangential_smoothing_iterations: tangential_iterations,
            ..CollisionSettings::default()
        };
        let (out, _, resolver) = resolve(&topology, &settings, &rest, &full);
        assert!(
            find_self_intersections(&topology, &out).is_empty(),
            "scale {scale_iterations}, tangential {tangential_iterations}: intersects"
        );
        (out, resolver.delta_scales().to_vec())
    };
    let (plain, main_scales) = run(0, 0);
    // Tangential smoothing moves inner vertices off their segments, never a sheet's border
    // vertex, and leaves the scales alone.
    let (tangential, tangential_scales) = run(0, 2);
    assert_eq!(tangential_scales, main_scales);
    assert_ne!(tangential, plain);
    let on_border = |p: Vec3| [p.x, p.y].iter().any(|&c| c == 0.0 || c == 1.0);
    for v in 0..rest.len() {
        if tangential[v] != plain[v] {
            assert!(!on_border(rest[v]), "border vertex {v} moved");
        }
    }
    // Delta-scale smoothing alone keeps every vertex at mush + scale * delta (the mush is the
    // rest pose here), and only lowers scales.
    let (scaled, scales) = run(2, 0);
    for v in 0..rest.len() {
        let expected = rest[v] + (full[v] - rest[v]) * scales[v];
        assert!((scaled[v] - expected).length() < 1e-5, "vertex {v}");
    }
    // Both together: the scale change and the tangential move. (This motion gives the pass
    // no event of its own: stops short of its target are exercised on the characters.)
    let (both, both_scales) = run(2, 2);
    assert_ne!(both, scaled);
    for lowered in [&scales, &both_scales] {
        assert!(lowered.iter().zip(&main_scales).all(|(a, b)| a <= b));
        assert!(lowered.iter().zip(&main_scales).any(|(a, b)| a < b));
    }
}

#[test]
fn a_free_motion_is_left_exactly_alone() {
    let (rest, indices, count_a) = two_sheets(0.5);
    let topology = topology_of(&rest, &indices);
    let full = moved(&rest, count_a, 0.3);
    let (out, report, resolver) = resolve(&topology, &CollisionSettings::default(), &rest, &full);
    assert_eq!(out, full);
    assert_eq!(report.event_count, 0);
    assert_eq!(report.min_delta_scale, 1.0);
    assert!(resolver.delta_scales().iter().all(|&a| a == 1.0));
}

#[test]
fn a_mush_that_already_intersects_is_reported_not_frozen() {
    // B tilted through A at the start: the mush intersects.
    let (rest, indices, count_a) = two_sheets(0.5);
    let topology = topology_of(&rest, &indices);
    let tilt = |p: &Vec3| Vec3::new(p.x, p.y, p.z - 0.5 + (p.x - 0.48) * 0.8);
    let mush: Vec<Vec3> = rest
        .iter()
        .enumerate()
        .map(|(i, p)| if i >= count_a { tilt(p) } else { *p })
        .collect();
    assert!(!find_self_intersections(&topology, &mush).is_empty());
    let full = moved(&mush, count_a, 0.05);
    let (_, report, resolver) = resolve(&topology, &CollisionSettings::default(), &mush, &full);
    assert!(report.mush_contact_count > 0, "{report:?}");
    let frozen_at_start = resolver
        .delta_scales()
        .iter()
        .filter(|&&a| a == 0.0)
        .count();
    assert!(
        frozen_at_start < (topology.vertex_count() - count_a) / 2,
        "{frozen_at_start} vertices frozen at the mush"
    );
}

#[test]
fn pairs_intersecting_in_the_rest_mesh_are_excluded() {
    // Rest: B crosses A (an artist's overlap); the motion pushes B further through A, which
    // moves the crossing onto faces that did not meet at rest.
    let (flat, indices, count_a) = two_sheets(0.0);
    let rest: Vec<Vec3> = flat
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if i >= count_a {
                *p + Vec3::Z * (p.x - 0.48)
            } else {
                *p
            }
        })
        .collect();
    let topology = topology_of(&rest, &indices);
    let rest_pairs = find_self_intersections(&topology, &rest);
    assert!(!rest_pairs.is_empty());
    let full = moved(&rest, count_a, -0.1);
    let full_pairs = find_self_intersections(&topology, &full);
    assert!(
        full_pairs.iter().any(|p| !rest_pairs.contains(p)),
        "the unresolved motion adds pairs"
    );
    let (out, report, resolver) = resolve(&topology, &CollisionSettings::default(), &rest, &full);
    assert!(resolver.rest_intersection_count() > 0);
    // Candidates inside the overlap (all their face pairs overlap at rest) are left alone ...
    assert!(report.excluded_pair_count > 0, "{report:?}");
    // ... but the overlap does not spread to new faces.
    let out_pairs = find_self_intersections(&topology, &out);
    let added: Vec<_> = out_pairs
        .iter()
        .filter(|p| !rest_pairs.contains(p))
        .collect();
    assert!(added.is_empty(), "pairs beyond the rest overlap: {added:?}");
    // Only vertices near the crossing stop; B's far side keeps most of its delta (scale
    // smoothing fades the stop out over a few rings).
    assert!(
        report.frozen_vertex_count * 4 < rest.len() as u64,
        "{report:?}"
    );
    let scales = resolver.delta_scales();
    for i in count_a..rest.len() {
        if rest[i].x > 0.75 {
            assert!(scales[i] > 0.8, "vertex {i} at {}: {}", rest[i], scales[i]);
        }
    }
}

#[test]
fn a_mask_outside_the_contact_leaves_it_unresolved() {
    let (rest, indices, count_a) = two_sheets(0.5);
    let topology = topology_of(&rest, &indices);
    let full = moved(&rest, count_a, -1.0);
    let settings = CollisionSettings {
        mask: Some(vec![0.0; rest.len()]),
        ..CollisionSettings::default()
    };
    let (out, report, _) = resolve(&topology, &settings, &rest, &full);
    assert_eq!(out, full);
    assert_eq!(report.event_count, 0);
    let wrong = CollisionSettings {
        mask: Some(vec![1.0; 3]),
        ..CollisionSettings::default()
    };
    assert!(CollisionResolver::new(&topology, &wrong).is_err());
}

#[test]
fn a_pair_touching_in_the_mush_keeps_its_mush_position() {
    // B tilted so its left column lies 1e-7 above A (within a sixteenth of the minimum
    // separation: a contact), pushed down through A.
    let (flat, indices, count_a) = two_sheets(0.0);
    let mush: Vec<Vec3> = flat
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if i >= count_a {
                Vec3::new(p.x, p.y, (p.x - 0.13) * 0.5 + 1e-7)
            } else {
                *p
            }
        })
        .collect();
    let topology = topology_of(&mush, &indices);
    assert!(find_self_intersections(&topology, &mush).is_empty());
    let full = moved(&mush, count_a, -0.05);
    let (out, report, resolver) = resolve(&topology, &CollisionSettings::default(), &mush, &full);
    assert!(report.mush_contact_count > 0, "{report:?}");
    let touching: Vec<usize> = (count_a..mush.len())
        .filter(|&i| mush[i].z < 1e-6)
        .collect();
    assert_eq!(touching.len(), 7, "B's left column");
    for &i in &touching {
        assert_eq!(resolver.delta_scales()[i], 0.0, "vertex {i}");
        assert_eq!(out[i], mush[i], "vertex {i}");
    }
    // The rest of B moves as far as it can and nothing passes through A.
    assert!(report.event_count > 0);
    assert!(find_self_intersections(&topology, &out).is_empty());
    assert!(
        out[count_a..]
            .iter()
            .zip(&mush[count_a..])
            .any(|(o, m)| o != m)
    );
}

/// Sheet B of [`two_sheets`] pushed through sheet A, each of its points moved to
/// `moved(point)`: the mesh in double precision with the triangulation's edges.
struct SlidingSheets {
    topology: Topology,
    count_a: usize,
    start: Vec<DVec3>,
    end: Vec<DVec3>,
    edges: Vec<[u32; 2]>,
}

impl SlidingSheets {
    fn new(moved: impl Fn(DVec3) -> DVec3) -> Self {
        let (rest, indices, count_a) = two_sheets(0.3);
        let topology = topology_of(&rest, &indices);
        let start: Vec<DVec3> = rest.iter().map(|p| p.as_dvec3()).collect();
        let end = start
            .iter()
            .enumerate()
            .map(|(i, &p)| if i >= count_a { moved(p) } else { p })
            .collect();
        let edges = triangle_edges(&topology.triangles);
        Self {
            topology,
            count_a,
            start,
            end,
            edges,
        }
    }

    fn mesh(&self) -> SweptMesh<'_> {
        SweptMesh {
            start: &self.start,
            end: &self.end,
            triangles: &self.topology.triangles,
            edges: &self.edges,
            incidence: None,
            layout: None,
        }
    }
}

/// A pair as a sortable, hashable key: its kind (vertex-face first), then its vertices.
fn pair_key(pair: &Pair) -> (bool, [u32; 4]) {
    (pair.kind == CollisionKind::EdgeEdge, pair.vertices)
}

#[test]
fn a_sweep_over_more_pairs_than_the_broad_phase_gives_the_same_result() {
    use deltamush::sweep::events::{SweepParams, Verdict, sweep, sweep_pairs};

    // Sheet B pushed through sheet A, with a sideways slide so pairs meet at many times.
    let sheets = SlidingSheets::new(|p| p + DVec3::new(0.05, 0.0, -0.6));
    let (topology, count_a) = (&sheets.topology, sheets.count_a);
    let mesh = sheets.mesh();
    let params = SweepParams {
        min_separation: 1e-3,
        tolerance: 1e-5,
        max_iterations: 10_000,
        slack: 1e-12,
    };
    let keep = |_: &Pair| Verdict::Keep;
    let broad = sweep(&mesh, &params, None, &keep);
    assert!(broad.events.len() > 10, "{} events", broad.events.len());

    // Every vertex of B against every triangle of A and back, plus the pairs of boxes grown
    // by the whole separation (twice the broad phase's margin): a superset, whose extra pairs
    // the classification must drop without changing anything.
    let mut pairs = candidate_pairs(&mesh, params.min_separation, None);
    let extra = pairs.len();
    for v in count_a as u32..sheets.start.len() as u32 {
        for t in topology
            .triangles
            .iter()
            .filter(|t| (t[0] as usize) < count_a)
        {
            pairs.push(Pair {
                kind: CollisionKind::VertexFace,
                vertices: [v, t[0], t[1], t[2]],
            });
        }
    }
    pairs.sort_by_key(pair_key);
    pairs.dedup();
    assert!(pairs.len() > extra * 2, "{} pairs vs {extra}", pairs.len());
    let given = sweep_pairs(&mesh, &params, pairs, &keep);
    assert_eq!(given.stop, broad.stop);
    assert_eq!(given.events.len(), broad.events.len());
}

/// The broad phase grows each swept box by only half the minimum separation
/// (`broad_margin`): every pair the narrow phase finds within the separation over the whole
/// motion is still a candidate, while a smaller margin would lose some of them.
#[test]
fn the_broad_phase_margin_keeps_every_pair_that_comes_within_the_separation() {
    use std::collections::HashSet;

    use deltamush::ccd::narrow::CcdOptions;
    use deltamush::sweep::events::{SweepParams, broad_margin};

    // Sheet B pushed through sheet A with a slide and a twist, so pairs pass at every angle.
    let sheets = SlidingSheets::new(|p| p + DVec3::new(0.07 * p.y, -0.05 * p.x, -0.6));
    let (start, end, edges) = (&sheets.start, &sheets.end, &sheets.edges);
    let mesh = sheets.mesh();
    let params = SweepParams {
        min_separation: 0.04,
        tolerance: 1e-5,
        max_iterations: 10_000,
        slack: 1e-12,
    };
    // A capped query answers "hit" too, but only while some box may hold a contact, which a
    // pair whose grown boxes are apart never has.
    let options = CcdOptions {
        min_separation: params.min_separation,
        tolerance: params.tolerance,
        max_iterations: params.max_iterations,
        t_max: 1.0,
    };
    let corners = |pair: &Pair, at: &[DVec3]| pair.vertices.map(|v| at[v as usize]);
    let mut all = Vec::new();
    for v in 0..start.len() as u32 {
        for t in sheets.topology.triangles.iter().filter(|t| !t.contains(&v)) {
            all.push(Pair {
                kind: CollisionKind::VertexFace,
                vertices: [v, t[0], t[1], t[2]],
            });
        }
    }
    for (a, ea) in edges.iter().enumerate() {
        for eb in edges[a + 1..]
            .iter()
            .filter(|eb| !eb.iter().any(|v| ea.contains(v)))
        {
            all.push(Pair {
                kind: CollisionKind::EdgeEdge,
                vertices: [ea[0], ea[1], eb[0], eb[1]],
            });
        }
    }
    let moves = |pair: &Pair| {
        pair.vertices
            .iter()
            .any(|&v| start[v as usize] != end[v as usize])
    };
    let hits: Vec<Pair> = all
        .into_iter()
        .filter(|pair| moves(pair))
        .filter(|pair| {
            pair.ccd(corners(pair, start), corners(pair, end), &options)
                .hit
        })
        .collect();
    assert!(
        hits.len() > 100,
        "{} pairs come within the separation",
        hits.len()
    );
    let candidates_at = |margin: f64| -> HashSet<(bool, [u32; 4])> {
        candidate_pairs(&mesh, margin, None)
            .iter()
            .map(pair_key)
            .collect()
    };
    let kept = candidates_at(broad_margin(&params));
    let lost: Vec<&Pair> = hits
        .iter()
        .filter(|p| !kept.contains(&pair_key(p)))
        .collect();
    assert!(
        lost.is_empty(),
        "{} hits are not candidates: {:?}",
        lost.len(),
        &lost[..1]
    );
    let narrower = candidates_at(0.35 * params.min_separation);
    assert!(
        hits.iter().any(|p| !narrower.contains(&pair_key(p))),
        "a smaller margin loses nothing: the test would not notice a wrong one"
    );
}
