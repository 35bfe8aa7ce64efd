//! The event-driven sweep that scales delta vectors so the surface never passes through
//! itself (DESIGN section 3, the paper's section 4).
//!
//! Vertex paths run from the mush `s_i` to the full Delta Mush result `s_i + F_i d_i`; the
//! sweep ([`events`]) stops each vertex short of its first contact, which gives the per-vertex
//! delta scale `a_i`. Then the quality passes ([`quality`]: delta-scale smoothing, the paper's
//! tangential smoothing) move towards their combined target in one further sweep, checked as
//! the first, so every change of positions after the mush is a CCD-checked motion from a
//! state free of new intersections. Pairs already intersecting in the rest mesh are excluded
//! ([`exclusions`]); pairs in contact in the mush are reported and left out.
//!
//! [`events`]: crate::sweep::events
//! [`quality`]: crate::sweep::quality
//! [`exclusions`]: crate::sweep::exclusions

pub mod events;
pub mod exclusions;
pub mod groups;
pub mod pairs;
pub mod quality;
pub mod separation;

use std::time::Instant;

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::ccd::broad::{ElementIncidence, SweptMesh, triangle_edges};
use crate::ccd::laid_out::BroadLayout;
use crate::deformer::EvaluationReport;
use crate::error::{Error, Result};
use crate::intersections::{SelfIntersectionChecker, faces_intersect};
use crate::settings::CollisionSettings;
use crate::topology::Topology;
use events::{SweepOutcome, SweepParams, SweepStats, Verdict, point_at, sweep, sweep_pairs};
use exclusions::RestOverlaps;
use pairs::Pair;

/// Which elements a collision event involved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CollisionKind {
    /// `vertices[0]` against triangle `vertices[1..4]`.
    VertexFace,
    /// Edge `vertices[0..2]` against edge `vertices[2..4]`.
    EdgeEdge,
}

impl CollisionKind {
    /// How many of a pair's four corners belong to its first element.
    pub fn first_corners(self) -> usize {
        match self {
            CollisionKind::VertexFace => 1,
            CollisionKind::EdgeEdge => 2,
        }
    }
}

/// One resolved collision event of the last evaluation (welded vertex ids).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    /// Vertex-face or edge-edge.
    pub kind: CollisionKind,
    /// The four vertices, in the order [`CollisionKind`] describes.
    pub vertices: [u32; 4],
    /// Global sweep time of the event in [0, 1].
    pub time: f32,
}

/// Time spent in the parts of the last resolution, in milliseconds (all passes summed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ResolveTimings {
    /// Broad phase.
    pub broad_ms: f64,
    /// Classification of every candidate by distance bounds (parallel).
    pub narrow_ms: f64,
    /// Event loop: freezing, recomputation and every narrow-phase query.
    pub event_ms: f64,
    /// Quality targets (delta-scale and tangential smoothing), sweeps excluded.
    pub quality_ms: f64,
    /// Exact static checks (of the full result, the resolved result, the mush).
    pub check_ms: f64,
    /// Everything, conversions included.
    pub total_ms: f64,
    /// Vertices of the (last) focus region the sweep ran on (0 when the full result was
    /// clean).
    pub focus_vertex_count: usize,
    /// Whether the focused result still had a new pair and the sweep ran again on the focus
    /// grown by [`FOCUS_RINGS`] rings around it.
    pub refocused: bool,
    /// Whether the focused results still had a new pair and the sweep ran everywhere.
    pub widened: bool,
}

/// Rings of neighbours around new intersections that the focused sweep resolves.
pub const FOCUS_RINGS: usize = 3;

impl ResolveTimings {
    /// Adds the timings of one sweep.
    fn add(&mut self, stats: &SweepStats) {
        self.broad_ms += stats.broad_ms;
        self.narrow_ms += stats.narrow_ms;
        self.event_ms += stats.event_ms;
    }
}

/// Bind-time state of collision resolution plus the buffers it reuses every evaluation.
#[derive(Debug, Default)]
pub struct CollisionResolver {
    delta_scales: Vec<f32>,
    collisions: Vec<Collision>,
    settings: CollisionSettings,
    params: SweepParams,
    /// Every edge of the triangulation (diagonals of polygons included).
    edges: Vec<[u32; 2]>,
    /// The triangles and edges at each welded vertex, for the focused broad phases.
    incidence: ElementIncidence,
    /// The broad phase's hierarchies, laid out once from the rest pose.
    layout: BroadLayout,
    rest: RestOverlaps,
    /// The exact static check, its hierarchy laid out once from the rest pose.
    checker: SelfIntersectionChecker,
    /// Per welded vertex: inside the region of interest (`None` = everywhere).
    roi: Option<Vec<bool>>,
    /// The vertices the current sweep resolves around (`None` = everywhere).
    focus: Option<Vec<bool>>,
    /// Per welded vertex: on a boundary edge (tangential smoothing leaves these alone).
    boundary: Vec<bool>,
    timings: ResolveTimings,
    last_sweep: SweepStats,
}

impl Default for SweepParams {
    fn default() -> Self {
        Self {
            min_separation: 0.0,
            tolerance: 1e-6,
            max_iterations: 10_000,
            slack: 0.0,
        }
    }
}

impl CollisionResolver {
    /// Prepares resolution for a bound mesh: finds the pairs that already intersect in the
    /// rest mesh (excluded later), sizes buffers, converts relative settings to distances.
    pub fn new(topology: &Topology, settings: &CollisionSettings) -> Result<Self> {
        validate(topology, settings)?;
        // The rest pose in double precision: the scale of the settings, and the layouts of
        // the broad phase and the static check.
        let rest: Vec<DVec3> = topology.positions.iter().map(|p| p.as_dvec3()).collect();
        let diagonal = diagonal_of(&rest);
        let params = SweepParams {
            min_separation: settings.min_separation as f64 * diagonal,
            tolerance: (settings.ccd_tolerance_fraction() * diagonal).max(f64::MIN_POSITIVE),
            max_iterations: settings.ccd_max_iterations as u64,
            slack: 1e-9 * diagonal,
        };
        let edges = triangle_edges(&topology.triangles);
        let roi = settings.mask.as_ref().map(|mask| {
            let mut inside = vec![false; topology.vertex_count()];
            for (input, &welded) in topology.weld_map.iter().enumerate() {
                inside[welded as usize] |= mask[input] > 0.0;
            }
            inside
        });
        Ok(Self {
            delta_scales: vec![1.0; topology.vertex_count()],
            collisions: Vec::new(),
            settings: settings.clone(),
            params,
            incidence: ElementIncidence::new(topology.vertex_count(), &topology.triangles, &edges),
            layout: BroadLayout::new(&rest, &topology.triangles, &edges),
            edges,
            rest: RestOverlaps::new(topology, &rest),
            checker: SelfIntersectionChecker::with_layout_of(topology, &rest),
            roi,
            focus: None,
            boundary: boundary_vertices(topology),
            timings: ResolveTimings::default(),
            last_sweep: SweepStats::default(),
        })
    }

    /// Resolves one evaluation. `mush` is the smoothed deformed mesh (welded ids),
    /// `positions` holds the full Delta Mush result on entry and the resolved positions on
    /// return. Fills the collision fields of `report`.
    ///
    /// A full Delta Mush result with no intersecting face pair beyond the rest mesh's (exact
    /// static check) is returned as it is. Otherwise the sweep runs on the vertices within
    /// [`FOCUS_RINGS`] rings of the new intersections; if its result, rounded to `f32`, has a
    /// new pair that the mush does not have, the sweep runs again on that focus grown by
    /// [`FOCUS_RINGS`] rings around the pairs left, and if that result still has one, on the
    /// whole region of interest, which then adds no pair beyond those of the rest mesh and the
    /// mush. The mush's own new pairs no delta scaling can remove: they are kept, not hidden.
    ///
    /// The minimum separation is kept by the pairs the sweep runs on; a pair of the focused
    /// sweep with no vertex in the focus (one of them stopped by an event next to it) is kept
    /// from intersecting by the check, and may end closer than the separation.
    pub fn resolve(
        &mut self,
        topology: &Topology,
        mush: &[Vec3],
        positions: &mut [Vec3],
        report: &mut EvaluationReport,
    ) {
        let clock = Instant::now();
        self.timings = ResolveTimings::default();
        self.collisions.clear();
        let mush: Vec<DVec3> = mush.par_iter().map(|p| p.as_dvec3()).collect();
        let full: Vec<DVec3> = positions.par_iter().map(|p| p.as_dvec3()).collect();
        let fresh = self.new_intersections(topology, &full);
        report.event_count = 0;
        report.frozen_vertex_count = 0;
        report.candidate_pair_count = 0;
        report.excluded_pair_count = 0;
        report.mush_contact_count = 0;
        self.last_sweep = SweepStats::default();
        let mut scales = vec![1.0; mush.len()];
        if !fresh.is_empty() {
            let inputs = (mush.as_slice(), full.as_slice(), fresh.as_slice());
            let focus = self.region_around(topology, &fresh);
            let (mut current, left) =
                self.resolve_focused(topology, inputs, &focus, &mut scales, report);
            let mut more = self.needs_more(topology, &mush, &left);
            if more {
                // Once more with the focus grown around what was left (faces at its edge,
                // where vertices it stopped met faces outside it), before the whole region.
                let mut grown = self.region_around(topology, &left);
                for (g, &f) in grown.iter_mut().zip(&focus) {
                    *g |= f;
                }
                self.timings.refocused = true;
                self.collisions.clear();
                let (again, left) =
                    self.resolve_focused(topology, inputs, &grown, &mut scales, report);
                current = again;
                more = self.needs_more(topology, &mush, &left);
            }
            if more {
                self.timings.widened = true;
                self.collisions.clear();
                let roi = self.roi.clone();
                current = self.resolve_within(topology, &mush, &full, roi, &mut scales, report);
            }
            positions
                .par_iter_mut()
                .zip(&current)
                .for_each(|(out, p)| *out = p.as_vec3());
        }
        self.delta_scales
            .par_iter_mut()
            .zip(&scales)
            .for_each(|(out, &a)| *out = a as f32);
        report.min_delta_scale = self.delta_scales.iter().copied().fold(1.0, f32::min);
        // Every event counts, the quality passes' included, so the report agrees with
        // `collisions()`.
        report.event_count = self.collisions.len() as u64;
        self.timings.total_ms = clock.elapsed().as_secs_f64() * 1e3;
        report.collision_ms = self.timings.total_ms;
    }

    /// The sweep from the mush to the full result over the pairs touching `focus` (all with
    /// `None`), then the quality passes; returns the positions, fills `scales` and `report`.
    fn resolve_within(
        &mut self,
        topology: &Topology,
        mush: &[DVec3],
        full: &[DVec3],
        focus: Option<Vec<bool>>,
        scales: &mut [f64],
        report: &mut EvaluationReport,
    ) -> Vec<DVec3> {
        self.focus = focus;
        let main = self.run_sweep(topology, mush, full);
        // A vertex without a delta has nothing to scale: its stop time means nothing.
        scales.par_iter_mut().enumerate().for_each(|(v, a)| {
            *a = if mush[v] == full[v] {
                1.0
            } else {
                main.stop[v]
            };
        });
        let mut current: Vec<DVec3> = (0..mush.len())
            .into_par_iter()
            .map(|v| point_at(mush[v], full[v], scales[v]))
            .collect();
        report.frozen_vertex_count = scales.iter().filter(|&&a| a < 1.0).count() as u64;
        report.candidate_pair_count = main.stats.candidate_count;
        report.excluded_pair_count = main.stats.excluded_count;
        report.mush_contact_count = main.stats.start_contact_count;
        self.last_sweep = main.stats;
        self.collisions.extend_from_slice(&main.events);
        if !main.events.is_empty() {
            let near = main.near_pairs;
            self.smooth(topology, (mush, full), near, scales, &mut current);
        }
        current
    }

    /// The sweep and quality passes on the vertices of `focus`, then the check of its result
    /// (rounded to `f32`, as returned): the resolved positions and the new pairs they have
    /// ([`Self::new_intersections_left`]). `fresh` holds the new pairs of `full`.
    fn resolve_focused(
        &mut self,
        topology: &Topology,
        (mush, full, fresh): (&[DVec3], &[DVec3], &[[u32; 2]]),
        focus: &[bool],
        scales: &mut [f64],
        report: &mut EvaluationReport,
    ) -> (Vec<DVec3>, Vec<[u32; 2]>) {
        self.timings.focus_vertex_count = focus.iter().filter(|&&f| f).count();
        let mut current =
            self.resolve_within(topology, mush, full, Some(focus.to_vec()), scales, report);
        // Pairs outside the focus are kept apart by this check alone, not held at the
        // separation: it must see the positions as they are returned.
        round_to_f32(&mut current);
        let left = self.new_intersections_left(topology, (full, fresh), &current, focus);
        (current, left)
    }

    /// Whether `left`, the new pairs of a focused result, holds one that the mush does not
    /// have (the sweep must go on).
    fn needs_more(&mut self, topology: &Topology, mush: &[DVec3], left: &[[u32; 2]]) -> bool {
        !left.is_empty() && !self.all_in_mush(topology, mush, left)
    }

    /// Whether every face pair of `pairs` also intersects in the mush (each pair decided on
    /// its own: they are few, and a check of the whole region would refit the hierarchy).
    fn all_in_mush(&mut self, topology: &Topology, mush: &[DVec3], pairs: &[[u32; 2]]) -> bool {
        let clock = Instant::now();
        let all = pairs
            .par_iter()
            .all(|&[f, g]| faces_intersect(topology, mush, f, g));
        self.timings.check_ms += clock.elapsed().as_secs_f64() * 1e3;
        all
    }

    /// Face pairs intersecting at `points` that do not intersect in the rest mesh.
    fn new_intersections(&mut self, topology: &Topology, points: &[DVec3]) -> Vec<[u32; 2]> {
        let clock = Instant::now();
        let mut pairs = self.checker.intersecting_pairs(topology, points);
        pairs.retain(|p| !self.rest.contains(p));
        self.timings.check_ms += clock.elapsed().as_secs_f64() * 1e3;
        pairs
    }

    /// The new pairs of `current`, a state that differs from `full` (whose new pairs are
    /// `fresh`) only at some vertices, that the sweep over the pairs touching `focus` may have
    /// left: the pairs of `fresh` between two faces none of whose vertices moved (their
    /// triangles are as they were), and the new pairs, found afresh, involving a face with a
    /// moved vertex and a vertex outside the focus.
    ///
    /// The rest cannot be new. Two faces not intersecting in the mush, one of them with every
    /// vertex in the focus, have all their vertex-face and edge-edge pairs among the sweep's
    /// candidates (each has a vertex of that face), and the sweep keeps each such pair apart
    /// from the mush on (or holds it still where it starts in contact), the quality pass
    /// checking every pair it moves: the faces never touch. So a new pair of `current` not
    /// in `fresh` has two faces each with a vertex outside the focus, one of them with a moved
    /// vertex; unless both faces intersect in the mush, which no sweep changes and
    /// [`Self::all_in_mush`] accepts anyway.
    fn new_intersections_left(
        &mut self,
        topology: &Topology,
        (full, fresh): (&[DVec3], &[[u32; 2]]),
        current: &[DVec3],
        focus: &[bool],
    ) -> Vec<[u32; 2]> {
        let clock = Instant::now();
        let moved: Vec<bool> = current.par_iter().zip(full).map(|(c, f)| c != f).collect();
        let corners = |f: usize| topology.face(f);
        let face_count = topology.face_count();
        let changed_face: Vec<bool> = (0..face_count)
            .into_par_iter()
            .map(|f| corners(f).iter().any(|&v| moved[v as usize]))
            .collect();
        // Every corner of a changed face reaching outside the focus, so that each triangle of
        // such a face is among those the check starts from.
        let open = |f: usize| changed_face[f] && corners(f).iter().any(|&v| !focus[v as usize]);
        let mut starts = vec![false; current.len()];
        for f in (0..face_count).filter(|&f| open(f)) {
            for &v in corners(f) {
                starts[v as usize] = true;
            }
        }
        let untouched = |f: u32| !changed_face[f as usize];
        let mut left: Vec<[u32; 2]> = fresh
            .iter()
            .copied()
            .filter(|&[f, g]| untouched(f) && untouched(g))
            .collect();
        let mut near = self
            .checker
            .intersecting_pairs_near(topology, current, &starts);
        near.retain(|p| !self.rest.contains(p));
        left.extend(near);
        left.sort_unstable();
        left.dedup();
        self.timings.check_ms += clock.elapsed().as_secs_f64() * 1e3;
        left
    }

    /// Vertices within [`FOCUS_RINGS`] rings of the faces of `pairs`, inside the region of
    /// interest.
    fn region_around(&self, topology: &Topology, pairs: &[[u32; 2]]) -> Vec<bool> {
        let mut region = vertices_of_faces(topology, pairs);
        // Ring by ring from the faces' vertices (the neighbour relation is symmetric).
        let mut ring: Vec<u32> = (0..region.len() as u32)
            .filter(|&v| region[v as usize])
            .collect();
        for _ in 0..FOCUS_RINGS {
            let mut next = Vec::new();
            for &v in &ring {
                for &n in topology.neighbors(v) {
                    if !region[n as usize] {
                        region[n as usize] = true;
                        next.push(n);
                    }
                }
            }
            ring = next;
        }
        if let Some(roi) = &self.roi {
            for (inside, &r) in region.iter_mut().zip(roi) {
                *inside &= r;
            }
        }
        region
    }

    /// Per welded vertex delta scale a_i of the last evaluation (1 = full delta).
    pub fn delta_scales(&self) -> &[f32] {
        &self.delta_scales
    }

    /// The events of the last evaluation, in the order they were resolved (the main sweep's,
    /// then those of the quality passes).
    pub fn collisions(&self) -> &[Collision] {
        &self.collisions
    }

    /// Where the time of the last resolution went.
    pub fn timings(&self) -> &ResolveTimings {
        &self.timings
    }

    /// Counts of the main sweep of the last resolution (filtered pairs, queries run, ...).
    pub fn last_sweep(&self) -> &SweepStats {
        &self.last_sweep
    }

    /// Number of face pairs intersecting in the rest mesh (their candidates are excluded).
    pub fn rest_intersection_count(&self) -> usize {
        self.rest.face_pair_count()
    }

    /// One checked sweep from `start` to `end` with this resolver's exclusions: over
    /// `pairs` if given (they must hold all the motion's candidates), else over a broad
    /// phase's.
    fn run_sweep_over(
        &mut self,
        topology: &Topology,
        start: &[DVec3],
        end: &[DVec3],
        pairs: Option<Vec<Pair>>,
    ) -> SweepOutcome {
        let mesh = SweptMesh {
            start,
            end,
            triangles: &topology.triangles,
            edges: &self.edges,
            incidence: Some(&self.incidence),
            layout: Some(&self.layout),
        };
        let rest = &self.rest;
        let verdict = |pair: &Pair| {
            if rest.excludes(pair) {
                Verdict::Exclude
            } else {
                Verdict::Keep
            }
        };
        let outcome = match pairs {
            Some(pairs) => sweep_pairs(&mesh, &self.params, pairs, &verdict),
            None => sweep(&mesh, &self.params, self.focus.as_deref(), &verdict),
        };
        self.timings.add(&outcome.stats);
        outcome
    }

    /// One checked sweep from `start` to `end` with this resolver's exclusions.
    fn run_sweep(&mut self, topology: &Topology, start: &[DVec3], end: &[DVec3]) -> SweepOutcome {
        self.run_sweep_over(topology, start, end, None)
    }

    /// A quality pass's checked sweep: its targets move only focus vertices, so the pairs
    /// with a moving vertex are exactly those with a moving focus vertex, and the broad phase
    /// is focused on the (few) moving vertices.
    fn run_pass(&mut self, topology: &Topology, start: &[DVec3], end: &[DVec3]) -> SweepOutcome {
        let focus = self.focus.take();
        self.focus = Some((0..start.len()).map(|v| start[v] != end[v]).collect());
        let outcome = self.run_sweep(topology, start, end);
        self.focus = focus;
        outcome
    }

    /// The quality passes as one checked motion from `current` (= mush + scales * delta)
    /// towards [`Self::quality_target`]; a vertex an event stops keeps the same fraction of
    /// the scale change and of the move. Moves shorter than the minimum separation are not
    /// made ([`drop_short_moves`]). Without tangential smoothing every vertex stays on
    /// its segment from the mush to the full result, so the main sweep's `near` pairs (those
    /// it did not prove apart along those segments) with a moving vertex are all the
    /// candidates and no broad phase runs; with it, the broad phase is focused on the moving
    /// vertices.
    fn smooth(
        &mut self,
        topology: &Topology,
        (mush, full): (&[DVec3], &[DVec3]),
        near: Vec<Pair>,
        scales: &mut [f64],
        current: &mut [DVec3],
    ) {
        let tangential = self.settings.tangential_smoothing_iterations > 0;
        if self.settings.scale_smoothing_iterations == 0 && !tangential {
            return;
        }
        let clock = Instant::now();
        let (mut target_scales, mut target) = self.quality_target(topology, (mush, full), scales);
        let shortest = self.params.min_separation;
        drop_short_moves(
            shortest,
            (scales, current),
            (&mut target_scales, &mut target),
        );
        // Without tangential smoothing the motion stays on the segments: the near pairs serve.
        let near_moving = (!tangential).then(|| moving_pairs(near, current, &target));
        self.timings.quality_ms += clock.elapsed().as_secs_f64() * 1e3;
        let pass = match near_moving {
            Some(pairs) => self.run_sweep_over(topology, current, &target, Some(pairs)),
            None => self.run_pass(topology, current, &target),
        };
        scales
            .par_iter_mut()
            .zip(current.par_iter_mut())
            .enumerate()
            .for_each(|(v, (scale, point))| {
                *scale += pass.stop[v] * (target_scales[v] - *scale);
                *point = point_at(*point, target[v], pass.stop[v]);
            });
        self.collisions.extend_from_slice(&pass.events);
    }

    /// The quality passes' target: the smoothed delta scales, and the positions they give,
    /// moved on by the paper's tangential smoothing at the vertices at or next to a lowered
    /// scale (not boundary vertices).
    fn quality_target(
        &self,
        topology: &Topology,
        (mush, full): (&[DVec3], &[DVec3]),
        scales: &[f64],
    ) -> (Vec<f64>, Vec<DVec3>) {
        let focus = self.focus.as_deref();
        let iterations = self.settings.scale_smoothing_iterations;
        let target_scales = quality::smoothed_scales(topology, scales, iterations, focus);
        let on_segments: Vec<DVec3> = (0..mush.len())
            .into_par_iter()
            .map(|v| point_at(mush[v], full[v], target_scales[v]))
            .collect();
        let iterations = self.settings.tangential_smoothing_iterations;
        if iterations == 0 {
            return (target_scales, on_segments);
        }
        let mut affected = quality::affected_vertices(topology, &target_scales, focus);
        for (a, &on_boundary) in affected.iter_mut().zip(&self.boundary) {
            *a &= !on_boundary;
        }
        let target = quality::tangential_target(topology, &on_segments, &affected, iterations);
        (target_scales, target)
    }
}

/// Sets the target of every vertex whose move from `current` is shorter than `shortest` back
/// to where it is, at its scale. Such a move is below the gap the sweep keeps between
/// surfaces, yet its vertex would cost the sweep as much as one that moves far: at
/// MakeHuman's fists, 5,233 of the 9,469 vertices the quality target moves.
fn drop_short_moves(
    shortest: f64,
    (scales, current): (&[f64], &[DVec3]),
    (target_scales, target): (&mut [f64], &mut [DVec3]),
) {
    target_scales
        .par_iter_mut()
        .zip(target.par_iter_mut())
        .enumerate()
        .filter(|(v, (_, point))| (**point - current[*v]).length() < shortest)
        .for_each(|(v, (scale, point))| {
            *scale = scales[v];
            *point = current[v];
        });
}

/// The pairs of `pairs` with a vertex that moves from `current` to `target`.
fn moving_pairs(pairs: Vec<Pair>, current: &[DVec3], target: &[DVec3]) -> Vec<Pair> {
    let moving: Vec<bool> = current
        .par_iter()
        .zip(target)
        .map(|(c, t)| c != t)
        .collect();
    pairs
        .into_par_iter()
        .filter(|pair| pair.vertices.iter().any(|&v| moving[v as usize]))
        .collect()
}

/// Rounds `points` to the `f32` values the caller receives.
fn round_to_f32(points: &mut [DVec3]) {
    points
        .par_iter_mut()
        .for_each(|p| *p = p.as_vec3().as_dvec3());
}

/// Checks the collision settings against the mesh.
fn validate(topology: &Topology, settings: &CollisionSettings) -> Result<()> {
    let ms = settings.min_separation;
    if !(ms.is_finite() && settings.ccd_tolerance.is_finite()) {
        return Err(Error::non_finite(format!(
            "collision min_separation = {ms} / ccd_tolerance = {} is not finite",
            settings.ccd_tolerance
        )));
    }
    if ms < 0.0 || settings.ccd_tolerance < 0.0 {
        return Err(Error::invalid(format!(
            "collision min_separation = {ms} and ccd_tolerance = {} (0 = follow the separation) \
             must be >= 0",
            settings.ccd_tolerance
        )));
    }
    if let Some(mask) = &settings.mask {
        if mask.len() != topology.weld_map.len() {
            return Err(Error::count_mismatch(format!(
                "collision mask has {} values for {} input vertices",
                mask.len(),
                topology.weld_map.len()
            )));
        }
        if let Some(i) = mask.iter().position(|m| !m.is_finite()) {
            return Err(Error::non_finite(format!(
                "collision mask[{i}] = {} is not finite",
                mask[i]
            )));
        }
    }
    Ok(())
}

/// Flags the vertices of the faces in `pairs`.
fn vertices_of_faces(topology: &Topology, pairs: &[[u32; 2]]) -> Vec<bool> {
    let mut flags = vec![false; topology.vertex_count()];
    for &f in pairs.iter().flatten() {
        for &v in topology.face(f as usize) {
            flags[v as usize] = true;
        }
    }
    flags
}

/// Flags the welded vertices on a boundary edge.
fn boundary_vertices(topology: &Topology) -> Vec<bool> {
    let mut on_boundary = vec![false; topology.vertex_count()];
    for &e in &topology.boundary_edges {
        for v in topology.edges[e as usize] {
            on_boundary[v as usize] = true;
        }
    }
    on_boundary
}

/// Length of the diagonal of the bounding box of `points` (0 without points).
fn diagonal_of(points: &[DVec3]) -> f64 {
    let bounds = crate::ccd::broad::Aabb::of_points(points.iter().copied());
    if points.is_empty() {
        0.0
    } else {
        (bounds.max - bounds.min).length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::FaceList;

    /// Two unit squares of two triangles each, `a` at z = 0 and `b` at z = 1 (vertices 4..8),
    /// and the positions with `a`'s corner 2 pushed up through `b`.
    fn square_pierced_by_a_corner() -> (Topology, Vec<DVec3>, Vec<DVec3>) {
        let square = |z: f32| {
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| Vec3::new(x, y, z))
        };
        let points: Vec<Vec3> = square(0.0).into_iter().chain(square(1.0)).collect();
        let indices = [0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7];
        let faces = FaceList {
            sizes: None,
            indices: &indices,
        };
        let topology = Topology::build(&points, faces, -1.0).expect("valid mesh");
        let full: Vec<DVec3> = points.iter().map(|p| p.as_dvec3()).collect();
        let mut current = full.clone();
        current[2] = DVec3::new(0.8, 0.7, 2.0);
        (topology, full, current)
    }

    #[test]
    fn the_check_after_a_focused_sweep_looks_only_where_the_sweep_did_not() {
        let (topology, full, current) = square_pierced_by_a_corner();
        let mut resolver =
            CollisionResolver::new(&topology, &CollisionSettings::default()).expect("resolver");
        assert!(resolver.new_intersections(&topology, &full).is_empty());
        let mut left_with = |focus: &[bool]| {
            resolver.new_intersections_left(&topology, (&full, &[]), &current, focus)
        };
        // Faces with a vertex outside the focus on both sides, one of them moved: found.
        let pierced = vec![[0, 2], [1, 2], [1, 3]];
        assert_eq!(left_with(&[false; 8]), pierced);
        // Face 0 (0, 1, 2) and face 2 (4, 5, 6) each with a vertex out: their pair is found.
        let mut two_out = [true; 8];
        two_out[1] = false;
        two_out[5] = false;
        assert!(left_with(&two_out).contains(&[0, 2]));
        // Every vertex of the moved faces in the focus: the sweep checked every pair between
        // them and any other face, so the check does not look (a state the sweep would not
        // leave). Nor where only the unmoved faces reach outside it.
        let mut lower_square = [false; 8];
        lower_square[..4].fill(true);
        assert!(left_with(&lower_square).is_empty());
        let mut but_one = [true; 8];
        but_one[5] = false;
        assert!(left_with(&but_one).is_empty());
        assert!(left_with(&[true; 8]).is_empty());
    }

    #[test]
    fn moves_shorter_than_the_separation_are_dropped_and_the_rest_kept() {
        let current = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let scales = vec![1.0, 0.5, 0.25, 0.0];
        // Moves of 0.1, exactly 0.5, 0.49 and none, against a separation of 0.5.
        let mut target = vec![
            DVec3::new(0.1, 0.0, 0.0),
            DVec3::X + DVec3::Y * 0.5,
            DVec3::Y - DVec3::Z * 0.49,
            DVec3::Z,
        ];
        let mut target_scales = vec![0.9, 0.4, 0.2, 0.0];
        let kept = (target[1], target_scales[1]);
        drop_short_moves(0.5, (&scales, &current), (&mut target_scales, &mut target));
        assert_eq!((target[1], target_scales[1]), kept);
        for v in [0, 2, 3] {
            assert_eq!(
                (target[v], target_scales[v]),
                (current[v], scales[v]),
                "{v}"
            );
        }
        // No separation, no move dropped.
        let mut moved = vec![DVec3::splat(1e-300); 4];
        let mut moved_scales = vec![0.5; 4];
        drop_short_moves(0.0, (&scales, &current), (&mut moved_scales, &mut moved));
        assert_eq!(moved[0], DVec3::splat(1e-300));
        assert_eq!(moved_scales[0], 0.5);
    }
}
