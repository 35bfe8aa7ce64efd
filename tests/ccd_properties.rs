//! Properties of the narrow phase on the shared queries whose exact answer is known: the
//! transformations below keep the exact answer, so they must keep zero false negatives.
//!
//! - Scaling every coordinate by 2^k (exact in floating point), with and without scaling the
//!   tolerance, for k in {-30, -10, 10, 30}.
//! - Swapping the two edges, reversing an edge, permuting the triangle's vertices, and
//!   reversing time (start and end swapped, t -> 1 - t).
//! - The scale-invariant entry points give bit-identical answers on 2^k-scaled queries.
//! - Random exact crossings at t = 1/2 (dyadic coordinates) are hit with `toi <= 1/2`.
//!
//! All handcrafted queries and every 16th simulation query are used, with an iteration cap
//! of 10^4: the cap can only turn an answer into a hit, so it cannot hide a false negative.

mod common_ccd;

use std::sync::OnceLock;

use common_ccd::{Query, all_query_files};
use deltamush::ccd::narrow::{
    CcdOptions, CcdResult, Primitive, edge_edge_ccd, edge_edge_ccd_scale_invariant,
    vertex_face_ccd, vertex_face_ccd_scale_invariant,
};
use glam::DVec3;
use rayon::prelude::*;

fn sample() -> &'static [Query] {
    static SAMPLE: OnceLock<Vec<Query>> = OnceLock::new();
    SAMPLE.get_or_init(|| {
        all_query_files()
            .into_iter()
            .flat_map(|f| {
                let step = if f.folder.starts_with("simulation") {
                    16
                } else {
                    1
                };
                f.queries.into_iter().step_by(step)
            })
            .collect()
    })
}

fn options() -> CcdOptions {
    CcdOptions {
        max_iterations: 10_000,
        ..CcdOptions::default()
    }
}

fn run(q: &Query, o: &CcdOptions) -> CcdResult {
    match q.primitive {
        Primitive::VertexFace => vertex_face_ccd(q.start, q.end, o),
        Primitive::EdgeEdge => edge_edge_ccd(q.start, q.end, o),
    }
}

/// Applies `transform` to every sampled query it accepts (`None` = not applicable), and
/// asserts no transformed contact is missed. Returns (queries, false positives).
fn check_no_false_negative(
    name: &str,
    transform: impl Fn(&Query) -> Option<(Query, CcdOptions)> + Sync,
) -> (usize, usize) {
    check_runner_has_no_false_negative(name, run, transform)
}

/// [`check_no_false_negative`] with the entry point `runner`.
fn check_runner_has_no_false_negative(
    name: &str,
    runner: fn(&Query, &CcdOptions) -> CcdResult,
    transform: impl Fn(&Query) -> Option<(Query, CcdOptions)> + Sync,
) -> (usize, usize) {
    let outcomes: Vec<(bool, bool)> = sample()
        .par_iter()
        .filter_map(|q| transform(q).map(|(t, o)| (t.truth, runner(&t, &o).hit)))
        .collect();
    let missed = outcomes
        .iter()
        .filter(|(truth, hit)| *truth && !hit)
        .count();
    let fp = outcomes
        .iter()
        .filter(|(truth, hit)| !truth && *hit)
        .count();
    println!("{name}: {} queries, {missed} FN, {fp} FP", outcomes.len());
    assert_eq!(missed, 0, "{name}: {missed} false negatives");
    assert!(!outcomes.is_empty(), "{name}: no query applies");
    (outcomes.len(), fp)
}

fn scaled(q: &Query, s: f64) -> Query {
    Query {
        start: q.start.map(|p| p * s),
        end: q.end.map(|p| p * s),
        ..*q
    }
}

fn with_points(q: &Query, order: [usize; 4]) -> Query {
    Query {
        start: order.map(|k| q.start[k]),
        end: order.map(|k| q.end[k]),
        ..*q
    }
}

fn only(primitive: Primitive, q: &Query, order: [usize; 4]) -> Option<(Query, CcdOptions)> {
    (q.primitive == primitive).then(|| (with_points(q, order), options()))
}

#[test]
fn untransformed_sample_has_no_false_negative() {
    let (n, _) = check_no_false_negative("identity", |q| Some((*q, options())));
    assert!(n > 8000, "sample of {n} queries");
}

#[test]
fn scaling_by_powers_of_two_keeps_every_contact() {
    for k in [-30, -10, 10, 30] {
        let s = 2.0_f64.powi(k);
        check_no_false_negative(&format!("2^{k}, tolerance kept"), |q| {
            Some((scaled(q, s), options()))
        });
        let tol = CcdOptions {
            tolerance: options().tolerance * s,
            ..options()
        };
        check_no_false_negative(&format!("2^{k}, tolerance scaled"), |q| {
            Some((scaled(q, s), tol))
        });
    }
}

/// Reorders the points of every query of `primitive` as each of `orders` says.
fn check_reorderings(primitive: Primitive, orders: &[(&str, [usize; 4])]) {
    for (name, order) in orders {
        check_no_false_negative(name, |q| only(primitive, q, *order));
    }
}

#[test]
fn swapping_reversing_edges_and_permuting_triangles_keeps_every_contact() {
    check_reorderings(
        Primitive::EdgeEdge,
        &[
            ("edges swapped", [2, 3, 0, 1]),
            ("edge a reversed", [1, 0, 2, 3]),
            ("edge b reversed", [0, 1, 3, 2]),
        ],
    );
    check_reorderings(
        Primitive::VertexFace,
        &[
            ("triangle rotated once", [0, 2, 3, 1]),
            ("triangle rotated twice", [0, 3, 1, 2]),
            ("triangle flipped", [0, 1, 3, 2]),
        ],
    );
}

#[test]
fn reversing_time_keeps_every_contact() {
    check_no_false_negative("time reversed", |q| {
        let reversed = Query {
            start: q.end,
            end: q.start,
            ..*q
        };
        Some((reversed, options()))
    });
}

fn run_scale_invariant(q: &Query, o: &CcdOptions) -> CcdResult {
    match q.primitive {
        Primitive::VertexFace => vertex_face_ccd_scale_invariant(q.start, q.end, o),
        Primitive::EdgeEdge => edge_edge_ccd_scale_invariant(q.start, q.end, o),
    }
}

#[test]
fn scale_invariant_entry_points_answer_scaled_queries_identically() {
    let o = CcdOptions {
        max_iterations: 1_000,
        ..options()
    };
    for k in [-30, -10, 10, 30] {
        let s = 2.0_f64.powi(k);
        let o_scaled = CcdOptions {
            tolerance: o.tolerance * s,
            ..o
        };
        let differ = sample()
            .par_iter()
            .step_by(4)
            .filter(|q| {
                let a = run_scale_invariant(q, &o);
                let b = run_scale_invariant(&scaled(q, s), &o_scaled);
                a.hit != b.hit || a.toi != b.toi || a.output_tolerance * s != b.output_tolerance
            })
            .count();
        assert_eq!(differ, 0, "2^{k}: {differ} answers changed");
    }
}

#[test]
fn scale_invariant_entry_points_have_no_false_negative() {
    for k in [0, 30] {
        let s = 2.0_f64.powi(k);
        check_runner_has_no_false_negative(
            &format!("scale invariant, 2^{k}"),
            run_scale_invariant,
            |q| Some((scaled(q, s), options())),
        );
    }
}

#[test]
fn a_hit_of_a_scaled_query_keeps_its_time_of_impact_range() {
    // A point falling through a triangle at exactly t = 1/2, in metres and in "centimetres".
    let base = [DVec3::new(0.25, 0.25, 1.0), DVec3::ZERO, DVec3::X, DVec3::Y];
    let mut end = base;
    end[0].z = -1.0;
    for s in [1.0, 128.0, 1.0 / 128.0] {
        let r = vertex_face_ccd_scale_invariant(
            base.map(|p| p * s),
            end.map(|p| p * s),
            &CcdOptions {
                tolerance: 1e-6 * s,
                ..CcdOptions::default()
            },
        );
        assert!(
            r.hit && r.toi <= 0.5 && r.toi > 0.5 - 1e-5,
            "scale {s}: {r:?}"
        );
    }
}

mod random_crossings {
    //! Random crossings whose contact time is exactly 1/2: dyadic coordinates make every
    //! construction below exact, so the ground truth is known without rounding.

    use super::*;
    use proptest::prelude::*;

    /// A dyadic point with coordinates k / 64 in [-2, 2].
    fn point() -> impl Strategy<Value = DVec3> {
        [-128_i32..=128, -128..=128, -128..=128]
            .prop_map(|[x, y, z]| DVec3::new(x as f64, y as f64, z as f64) / 64.0)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The point passes through `a f0 + b f1 + c f2` at t = 1/2 while the whole scene
        /// also drifts with velocity `w`.
        #[test]
        fn point_through_triangle_is_hit_no_later_than_one_half(
            f in [point(), point(), point()],
            d in point(),
            w in point(),
            i in 0_u32..=8,
            j in 0_u32..=8,
        ) {
            let (a, b) = (f64::from(i) / 8.0, f64::from(j.min(8 - i)) / 8.0);
            let q = f[0] * a + f[1] * b + f[2] * (1.0 - a - b);
            let start = [q - d, f[0], f[1], f[2]];
            let end = [q + d + w, f[0] + w, f[1] + w, f[2] + w];
            let r = vertex_face_ccd(start, end, &CcdOptions::default());
            prop_assert!(r.hit && r.toi <= 0.5, "{r:?}");
        }

        /// Edge b sweeps through the point at parameter s of edge a at t = 1/2.
        #[test]
        fn edge_through_edge_is_hit_no_later_than_one_half(
            a0 in point(),
            a1 in point(),
            e in point(),
            d in point(),
            s in 0_u32..=8,
            r in 0_u32..=8,
        ) {
            let (s, r) = (f64::from(s) / 8.0, f64::from(r) / 8.0);
            let q = a0 + (a1 - a0) * s;
            let (b0, b1) = (q - e * r, q + e * (1.0 - r));
            let start = [a0, a1, b0 - d * 0.5, b1 - d * 0.5];
            let end = [a0, a1, b0 + d * 0.5, b1 + d * 0.5];
            let res = edge_edge_ccd(start, end, &CcdOptions::default());
            prop_assert!(res.hit && res.toi <= 0.5, "{res:?}");
        }
    }
}
