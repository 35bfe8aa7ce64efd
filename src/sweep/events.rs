//! The event-driven sweep over one linear motion `x_i(t) = start_i + t (end_i - start_i)`,
//! `t` in `[0, 1]`, in global time.
//!
//! One broad phase; every candidate classified in parallel by distance bounds (apart for
//! good, apart under this motion, or apart until a time, where it enters a priority queue and
//! its narrow phase runs when the sweep gets there); then, earliest first: a bound that comes
//! up runs the pair's narrow phase and queues its conservative time of impact (TOI), and a
//! TOI that comes up is an event: freeze the event's vertices at its
//! time (the CCD's minimum separation keeps them short of contact), and recompute only the
//! pairs that touch a newly frozen vertex, over the rest of the interval with frozen
//! vertices standing still. Pairs whose four vertices are all free keep their TOI: their
//! motion has not changed. So do pairs queued on a bound that holds however their corners
//! stop ([`FreeBound`]): they are replanned when it
//! comes up. A vertex's position at any time stays on its original segment,
//! so the one broad phase covers every later motion.
//!
//! A pair already within the contact distance of the minimum separation at the start is
//! swept with a smaller separation (a quarter, else a sixteenth), the largest it is provably
//! outside of (Euclidean distance above `sqrt(3)` times it). A pair closer than that is a
//! contact: it is counted, and its own vertices freeze at `t = 0` (an event at time 0), so
//! it never moves; the rest of its region moves on, checked against it as usual. Sweeping
//! such a pair with zero separation instead would let it end arbitrarily close, where
//! rounding the result to `f32` can make it cross: on MakeHuman that produced face pairs
//! intersecting in neither the start state nor the rest mesh.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;
use std::time::Instant;

use glam::DVec3;
use rayon::prelude::*;

use crate::ccd::broad::{Aabb, SweptMesh};
use crate::ccd::narrow::CcdOptions;
use crate::parallel::map_costliest_first;
use crate::sweep::groups::independent_groups;
use crate::sweep::pairs::{Pair, VertexPairs, candidate_pairs};
use crate::sweep::separation::{
    AxisProof, FreeBound, axis_proof, closest_points, contact_free_bound, plane_normals,
    provably_apart,
};
use crate::sweep::{Collision, CollisionKind};

/// Distances and CCD limits of one sweep, in the units of the coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepParams {
    /// Gap kept between elements (the CCD's minimum separation, an L-infinity distance).
    pub min_separation: f64,
    /// CCD co-domain tolerance.
    pub tolerance: f64,
    /// CCD iteration cap per query (0 = unlimited).
    pub max_iterations: u64,
    /// Rounding allowance of the cheap distance filter (a tiny fraction of the mesh size).
    pub slack: f64,
}

/// What the caller decides about a candidate before any narrow phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Sweep it.
    Keep,
    /// Not resolved here (outside the region of interest): dropped without counting.
    Ignore,
    /// Excluded on purpose (e.g. its faces already intersect in the rest mesh): counted.
    Exclude,
}

/// Counts and timings of one sweep.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SweepStats {
    /// Candidate pairs from the broad phase.
    pub candidate_count: u64,
    /// Candidates the caller excluded ([`Verdict::Exclude`]).
    pub excluded_count: u64,
    /// Candidates in contact at the start (closer than the smallest separation level, a
    /// sixteenth of the minimum separation): their vertices freeze at `t = 0`.
    pub start_contact_count: u64,
    /// Candidates proved apart by the distance filter, without a narrow phase.
    pub filtered_count: u64,
    /// Candidates that stay live: apart under the initial motion by a bound, or queued at a
    /// time before which they provably stay apart (their narrow phase runs lazily).
    pub moving_apart_count: u64,
    /// Narrow-phase queries run (all in the event loop).
    pub query_count: u64,
    /// Distance bounds that came up and were taken again (conservative advancement).
    pub refine_count: u64,
    /// Pairs recomputed because an event froze one of their vertices.
    pub recompute_count: u64,
    /// Milliseconds in the broad phase.
    pub broad_ms: f64,
    /// Milliseconds classifying every candidate by distance bounds (in parallel; no
    /// narrow-phase query runs there any more).
    pub narrow_ms: f64,
    /// Milliseconds in the event loop (recomputations included).
    pub event_ms: f64,
}

/// The result of one sweep.
#[derive(Clone, Debug, Default)]
pub struct SweepOutcome {
    /// Per vertex, the fraction of its motion it makes, in `[0, 1]` (1 = not stopped).
    pub stop: Vec<f64>,
    /// The events, in order.
    pub events: Vec<Collision>,
    /// The candidates not proved apart for good at the start (at the full minimum
    /// separation, for every motion that keeps each vertex on its segment from start to
    /// end) and not excluded: a later sweep whose vertices move along those segments needs
    /// no other pairs ([`sweep_pairs`]).
    pub near_pairs: Vec<Pair>,
    /// Counts and timings.
    pub stats: SweepStats,
}

/// Separations tried in turn for a pair already close at the start, as fractions of the
/// minimum separation.
const SEPARATION_LEVELS: [f64; 3] = [1.0, 0.25, 0.0625];

/// The smallest step of global time a distance bound must gain for a pair to wait for it;
/// below it the narrow phase runs. Conservative advancement slows to a crawl as a pair closes
/// in, where the narrow phase is quick to decide; the step also caps the bounds one pair can
/// go through between two replans at 64.
const MIN_BOUND_STEP: f64 = 1.0 / 64.0;

/// Independent groups of pairs per thread whose event loops run in parallel: a few, so
/// that groups of unequal work still share out.
const GROUPS_PER_THREAD: usize = 4;

/// The groups run in parallel when the largest holds less than this many tenths of the
/// pairs.
const SPREAD_LARGEST_TENTHS: usize = 6;

/// The fewest pairs planned in parallel; fewer are planned on the loop's own thread.
const MIN_PARALLEL_PLANS: usize = 64;

/// Bounds coming up that the event loop plans together, per thread: enough to share out,
/// few enough that little is planned again when one of them finds an early time of impact.
/// A loop batches them only where the batch reaches [`MIN_PARALLEL_PLANS`] (from 8 threads):
/// planned on one thread, a batch only adds the plans it throws away (at MakeHuman's hug on 2
/// threads, batches of 16 made 3,084 plans for 1,349 refinements).
const REFINE_BATCH_PER_THREAD: usize = 8;

/// The initial state of one candidate after the parallel classification.
#[derive(Clone, Copy, Debug)]
enum Start {
    /// Never comes within `separation`'s contact distance, whatever later freezing does:
    /// dropped.
    Apart { separation: f64 },
    /// Within the smallest separation level at the start: counted, and frozen at `t = 0`.
    Contact,
    /// Excluded by the caller: dropped and counted.
    Excluded,
    /// Not resolved here: dropped.
    Ignored,
    /// Swept with this separation; `next` is its first queue entry, if any: a time before
    /// which it provably stays apart, where its narrow phase runs when the sweep gets there
    /// (most pairs freeze or are recomputed before then, and never need a query).
    Live {
        separation: f64,
        next: Option<FreeBound>,
    },
}

/// What a recomputed pair does next.
#[derive(Clone, Copy, Debug)]
enum Plan {
    /// Nothing now: proved apart for the rest of the current motion.
    Idle,
    /// Nothing ever again: frozen, or apart however its vertices freeze from now on (it is
    /// no longer recomputed).
    Retired,
    /// Apart until global time `at`, where its narrow phase will run; `holds_when_frozen`
    /// if that stays true whatever freezes meanwhile (no event need replan it before then).
    Bound { at: f64, holds_when_frozen: bool },
    /// The narrow phase ran and found this conservative TOI.
    Hit(f64),
    /// The narrow phase ran and found no contact.
    Miss,
}

/// A queue entry of a pair, valid while `version` matches the pair's.
#[derive(Clone, Copy, Debug)]
struct Entry {
    time: f64,
    exact: bool,
    pair: u32,
    version: u32,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    /// Reversed, so the standard max-heap pops the earliest time first.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .time
            .total_cmp(&self.time)
            .then(other.pair.cmp(&self.pair))
    }
}

/// The event queue: the entries known before the loop starts, sorted once, and a heap of
/// those pushed while it runs, popped together earliest first. Most entries are initial ones,
/// and popping them from a sorted array costs far less than from a heap of all of them.
struct Queue {
    /// Initial entries, the earliest last.
    sorted: Vec<Entry>,
    heap: BinaryHeap<Entry>,
}

impl Queue {
    /// A queue holding `initial`, sorted on the threads if `parallel`.
    fn new(mut initial: Vec<Entry>, parallel: bool) -> Self {
        // `Entry`'s order is reversed (the greatest is the earliest), so ascending order
        // puts the earliest last.
        if parallel {
            initial.par_sort_unstable();
        } else {
            initial.sort_unstable();
        }
        Self {
            sorted: initial,
            heap: BinaryHeap::new(),
        }
    }

    /// Adds an entry.
    fn push(&mut self, entry: Entry) {
        self.heap.push(entry);
    }

    /// Removes and returns the earliest entry.
    fn pop(&mut self) -> Option<Entry> {
        match (self.sorted.last(), self.heap.peek()) {
            (Some(a), Some(b)) if b > a => self.heap.pop(),
            (Some(_), _) => self.sorted.pop(),
            (None, _) => self.heap.pop(),
        }
    }
}

/// Runs the sweep of `mesh` (start to end) over the pairs with a vertex in `focus` (all
/// without one), asking `verdict` about every candidate.
pub fn sweep(
    mesh: &SweptMesh<'_>,
    params: &SweepParams,
    focus: Option<&[bool]>,
    verdict: &(dyn Fn(&Pair) -> Verdict + Sync),
) -> SweepOutcome {
    let clock = Instant::now();
    let pairs = candidate_pairs(mesh, broad_margin(params), focus);
    let broad_ms = elapsed_ms(clock);
    let mut outcome = sweep_pairs(mesh, params, pairs, verdict);
    outcome.stats.broad_ms = broad_ms;
    outcome
}

/// How much the broad phase grows each element's swept box: half the minimum separation,
/// plus the rounding slack. The separation is an L-infinity distance, so two elements can come
/// within it only where their swept boxes come within it along every axis, that is where the
/// boxes, each grown by half of it, overlap. The narrow phase agrees: its ranges of
/// `F(t, u, v)` lie within the difference of the two elements' swept boxes, so a pair whose
/// grown boxes are apart can never be a hit (growing each box by the whole separation, as
/// DESIGN section 3 says, finds more pairs, at MakeHuman's fists half as many again, none of
/// which can come within the separation). The diagonal extents the broad phase also tests
/// grow by twice this, for the same reason ([`crate::ccd::diagonal`]).
pub fn broad_margin(params: &SweepParams) -> f64 {
    0.5 * params.min_separation + params.slack
}

/// [`sweep`] over the given candidates instead of a broad phase: `pairs` must hold every
/// pair of the motion's candidates (e.g. the [`SweepOutcome::near_pairs`] of an earlier
/// sweep over segments that hold this motion's), and may hold more.
pub fn sweep_pairs(
    mesh: &SweptMesh<'_>,
    params: &SweepParams,
    pairs: Vec<Pair>,
    verdict: &(dyn Fn(&Pair) -> Verdict + Sync),
) -> SweepOutcome {
    let mut stats = SweepStats {
        candidate_count: pairs.len() as u64,
        ..SweepStats::default()
    };
    let clock = Instant::now();
    let verdicts: Vec<Verdict> = pairs.par_iter().map(verdict).collect();
    let contact = contact_distance(params);
    let touching: Vec<bool> = pairs
        .par_iter()
        .zip(&verdicts)
        .map(|(pair, &v)| v == Verdict::Keep && touches_at_start(mesh.start, pair, contact))
        .collect();
    // The vertices of pairs in contact at the start stand still from the start: every pair
    // is classified under that motion, so none needs planning again when they freeze.
    let held = held_ends(mesh, &pairs, &touching);
    let mesh = &SweptMesh {
        end: held.as_deref().unwrap_or(mesh.end),
        ..*mesh
    };
    let travel: Vec<f64> = mesh
        .start
        .par_iter()
        .zip(mesh.end)
        .map(|(s, e)| (*e - *s).length())
        .collect();
    let starts: Vec<Start> = pairs
        .par_iter()
        .zip(verdicts.into_par_iter().zip(touching))
        .map(|(pair, (verdict, touching))| {
            if touching {
                Start::Contact
            } else {
                initial_state(mesh, &travel, params, pair, verdict)
            }
        })
        .collect();
    stats.narrow_ms = elapsed_ms(clock);
    count_starts(&starts, &mut stats);

    let clock = Instant::now();
    let (stop, events) = run_groups(mesh, params, &pairs, &starts, &mut stats);
    stats.event_ms = elapsed_ms(clock);
    SweepOutcome {
        stop,
        events,
        near_pairs: near_pairs(pairs, &starts, params.min_separation),
        stats,
    }
}

/// Runs the event loops of the independent groups of the pairs that take part in events
/// ([`independent_groups`]), in parallel, and merges their stop times and their events
/// (ordered as one loop over all pairs would have found them). Adds their counts to `stats`.
fn run_groups(
    mesh: &SweptMesh<'_>,
    params: &SweepParams,
    pairs: &[Pair],
    starts: &[Start],
    stats: &mut SweepStats,
) -> (Vec<f64>, Vec<Collision>) {
    let active: Vec<bool> = starts
        .iter()
        .map(|s| matches!(s, Start::Contact | Start::Live { .. }))
        .collect();
    let bins = GROUPS_PER_THREAD * rayon::current_num_threads();
    let mut groups = independent_groups(mesh.start.len(), pairs, &active, bins);
    // Pair counts stand for the loops' costs: the costliest start first.
    groups.sort_by_key(|group| Reverse(group.len()));
    // Either the groups share the threads, each planning its pairs one by one, or, when one
    // group holds most of the work, the groups run in turn and each plans in parallel.
    // (Nesting both would let a thread waiting inside one loop take up another whole loop.)
    let largest = groups.iter().map(Vec::len).max().unwrap_or(0);
    let total: usize = groups.iter().map(Vec::len).sum();
    let spread = largest * 10 < total * SPREAD_LARGEST_TENTHS;
    let (vertices, local) = local_ids(mesh.start.len(), pairs, &groups);
    let jobs: Vec<(&[u32], Vec<u32>)> = groups.iter().map(Vec::as_slice).zip(vertices).collect();
    // Each group's motion is gathered by the thread that runs its loop.
    let run = |(group, vertices): (&[u32], Vec<u32>)| {
        let motion = GroupMotion::gather((mesh, pairs, starts), group, vertices, &local);
        motion.run(params, !spread)
    };
    let results: Vec<GroupResult> = if spread {
        map_costliest_first(jobs, run)
    } else {
        jobs.into_iter().map(run).collect()
    };
    let mut stop = vec![1.0f64; mesh.start.len()];
    let mut events = Vec::new();
    for (result, group) in results.iter().zip(&groups) {
        stats.query_count += result.queries;
        stats.refine_count += result.refines;
        stats.recompute_count += result.recomputed;
        for (&v, &t) in result.vertices.iter().zip(&result.stop) {
            stop[v as usize] = stop[v as usize].min(t);
        }
        let global = |&(time, local, collision): &(f64, u32, Collision)| {
            let vertices = collision.vertices.map(|v| result.vertices[v as usize]);
            let collision = Collision {
                vertices,
                ..collision
            };
            (time, group[local as usize], collision)
        };
        events.extend(result.events.iter().map(global));
    }
    // One loop takes events earliest first, ties in pair order.
    events.sort_by(|(t, i, _), (u, j, _)| t.total_cmp(u).then(i.cmp(j)));
    (stop, events.into_iter().map(|(_, _, c)| c).collect())
}

/// One independent group's share of a sweep in its own vertex ids (`0..` in the order of
/// the global ids), so that its event loop's per-vertex state is the size of the group,
/// not of the mesh.
struct GroupMotion {
    /// The global id of each local vertex, ascending.
    vertices: Vec<u32>,
    /// Start and end of each local vertex.
    start: Vec<DVec3>,
    end: Vec<DVec3>,
    /// The group's pairs, in its order, with local vertex ids.
    pairs: Vec<Pair>,
    /// Their initial states.
    starts: Vec<Start>,
}

/// What one group's event loop found, in its local ids (events: time, local pair, local
/// vertices).
struct GroupResult {
    vertices: Vec<u32>,
    stop: Vec<f64>,
    events: Vec<(f64, u32, Collision)>,
    queries: u64,
    refines: u64,
    recomputed: u64,
}

impl GroupMotion {
    /// The motion of `group` (a list of pair indices) over its `vertices` (ascending global
    /// ids), whose local ids `local` gives ([`local_ids`]).
    fn gather(
        (mesh, pairs, starts): (&SweptMesh<'_>, &[Pair], &[Start]),
        group: &[u32],
        vertices: Vec<u32>,
        local: &[u32],
    ) -> Self {
        let of_local = |pick: &[DVec3]| vertices.iter().map(|&v| pick[v as usize]).collect();
        Self {
            start: of_local(mesh.start),
            end: of_local(mesh.end),
            pairs: group
                .iter()
                .map(|&i| {
                    let pair = pairs[i as usize];
                    Pair {
                        vertices: pair.vertices.map(|v| local[v as usize]),
                        ..pair
                    }
                })
                .collect(),
            starts: group.iter().map(|&i| starts[i as usize]).collect(),
            vertices,
        }
    }

    /// Runs this group's event loop (planning in parallel if `parallel`).
    fn run(self, params: &SweepParams, parallel: bool) -> GroupResult {
        let motion = Motion {
            start: &self.start,
            end: &self.end,
        };
        let mut state = EventLoop::new(motion, params, self.pairs, &self.starts, parallel);
        state.run();
        GroupResult {
            vertices: self.vertices,
            stop: state.stop,
            events: state.events,
            queries: state.queries,
            refines: state.refines,
            recomputed: state.recomputed,
        }
    }
}

/// The vertices of each of `groups` (lists of pair indices into `pairs`), ascending, and
/// every grouped vertex's position in its group's list. Groups share no vertex (each is a
/// union of linked components), so one map from global to local ids serves all.
fn local_ids(
    vertex_count: usize,
    pairs: &[Pair],
    groups: &[Vec<u32>],
) -> (Vec<Vec<u32>>, Vec<u32>) {
    const NONE: u32 = u32::MAX;
    let mut group_of = vec![NONE; vertex_count];
    for (g, group) in groups.iter().enumerate() {
        for &i in group {
            for v in pairs[i as usize].vertices {
                group_of[v as usize] = g as u32;
            }
        }
    }
    let mut vertices = vec![Vec::new(); groups.len()];
    let mut local = vec![NONE; vertex_count];
    for (v, &g) in group_of.iter().enumerate().filter(|(_, g)| **g != NONE) {
        let list = &mut vertices[g as usize];
        local[v] = list.len() as u32;
        list.push(v as u32);
    }
    (vertices, local)
}

/// The linear motion of an event loop's vertices.
#[derive(Clone, Copy)]
struct Motion<'a> {
    start: &'a [DVec3],
    end: &'a [DVec3],
}

/// The pairs whose initial state does not prove them apart at the full separation for any
/// motion along their segments, nor excludes them.
fn near_pairs(pairs: Vec<Pair>, starts: &[Start], min_separation: f64) -> Vec<Pair> {
    pairs
        .into_iter()
        .zip(starts)
        .filter(|(_, start)| match start {
            Start::Apart { separation } => *separation < min_separation,
            Start::Excluded | Start::Ignored => false,
            Start::Contact | Start::Live { .. } => true,
        })
        .map(|(pair, _)| pair)
        .collect()
}

/// The distance under which a pair counts as in contact at the start: the contact distance
/// (Euclidean) of the smallest separation level, plus the rounding slack.
fn contact_distance(params: &SweepParams) -> f64 {
    params.min_separation * SEPARATION_LEVELS[SEPARATION_LEVELS.len() - 1] * 3f64.sqrt()
        + params.slack
}

/// Whether the two elements of `pair` are within `contact` of each other at `start` (their
/// corners' boxes first, then their closest points).
fn touches_at_start(start: &[DVec3], pair: &Pair, contact: f64) -> bool {
    let x = corners(start, pair);
    let (first, second) = x.split_at(pair.kind.first_corners());
    let (a, b) = (
        Aabb::of_points(first.iter().copied()),
        Aabb::of_points(second.iter().copied()),
    );
    if a.gap(&b) > contact {
        return false;
    }
    let (p, q) = closest_points(pair.kind, &x);
    (p - q).length() <= contact
}

/// The end positions with the vertices of the pairs flagged `touching` held at their start
/// (`None` when no pair is flagged).
fn held_ends(mesh: &SweptMesh<'_>, pairs: &[Pair], touching: &[bool]) -> Option<Vec<DVec3>> {
    if !touching.contains(&true) {
        return None;
    }
    let mut end = mesh.end.to_vec();
    for (pair, _) in pairs.iter().zip(touching).filter(|(_, t)| **t) {
        for v in pair.vertices {
            end[v as usize] = mesh.start[v as usize];
        }
    }
    Some(end)
}

/// Milliseconds since `clock`.
fn elapsed_ms(clock: Instant) -> f64 {
    clock.elapsed().as_secs_f64() * 1e3
}

/// Adds the counts of the initial states to `stats`.
fn count_starts(starts: &[Start], stats: &mut SweepStats) {
    for start in starts {
        match start {
            Start::Apart { .. } => stats.filtered_count += 1,
            Start::Contact => stats.start_contact_count += 1,
            Start::Excluded => stats.excluded_count += 1,
            Start::Live { .. } => stats.moving_apart_count += 1,
            Start::Ignored => {}
        }
    }
}

/// The four corners of `pair` in `positions`.
fn corners(positions: &[DVec3], pair: &Pair) -> [DVec3; 4] {
    pair.vertices.map(|v| positions[v as usize])
}

/// The CCD options of a query with separation `separation`.
fn options(params: &SweepParams, separation: f64) -> CcdOptions {
    CcdOptions {
        min_separation: separation,
        tolerance: params.tolerance,
        max_iterations: params.max_iterations,
        t_max: 1.0,
    }
}

/// Classifies one candidate: filtered, excluded, in contact at the start, or live with its
/// first TOI over the whole motion.
fn initial_state(
    mesh: &SweptMesh<'_>,
    travel: &[f64],
    params: &SweepParams,
    pair: &Pair,
    verdict: Verdict,
) -> Start {
    match verdict {
        Verdict::Ignore => return Start::Ignored,
        Verdict::Exclude => return Start::Excluded,
        Verdict::Keep => {}
    }
    let start = corners(mesh.start, pair);
    let end = corners(mesh.end, pair);
    // Most candidates are separated by a plane normal whatever the freezing: apart for good
    // at the full separation, with no closest points needed.
    let normals = plane_normals(pair.kind, &start, &end);
    let widest = params.min_separation * SEPARATION_LEVELS[0] * 3f64.sqrt();
    let by_normals = axis_proof(pair.kind, &start, &end, &normals, widest, params.slack);
    if by_normals == AxisProof::Hull {
        return Start::Apart {
            separation: params.min_separation,
        };
    }
    let reach = pair.vertices.map(|v| travel[v as usize]);
    let (p, q) = closest_points(pair.kind, &start);
    let distance = (p - q).length();
    // The largest separation level the pair is provably outside of at the start: an
    // L-infinity separation s is reached no farther than s * sqrt(3) in Euclidean terms.
    SEPARATION_LEVELS
        .iter()
        .map(|level| params.min_separation * level)
        .find(|separation| distance > separation * 3f64.sqrt() + params.slack)
        .map_or(Start::Contact, |separation| {
            let gap = Gap {
                vector: p - q,
                reach: &reach,
                normals: if separation < params.min_separation {
                    Normals::Untried(normals)
                } else {
                    Normals::Tried(by_normals)
                },
            };
            bounded_state(pair.kind, &start, &end, gap, separation, params.slack)
        })
}

/// A pair's gap at the start (first element's closest point minus the second's) and how
/// far each of its corners travels.
#[derive(Clone, Copy)]
struct Gap<'a> {
    vector: DVec3,
    reach: &'a [f64; 4],
    /// The plane normals at the start and the end ([`plane_normals`]).
    normals: Normals,
}

/// A pair's plane normals at the start and the end ([`plane_normals`]), as
/// [`initial_state`] left them.
#[derive(Clone, Copy)]
enum Normals {
    /// Tried at the pair's own separation (the widest, [`SEPARATION_LEVELS`]`[0]`): what
    /// they proved there, short of [`AxisProof::Hull`].
    Tried(AxisProof),
    /// Still worth trying: they failed at a larger separation than the pair's.
    Untried([DVec3; 2]),
}

impl Gap<'_> {
    /// The axes [`axis_proof`] tries for this pair (zero ones are skipped).
    fn axes(&self) -> [DVec3; 3] {
        let [n0, n1] = match self.normals {
            Normals::Untried(normals) => normals,
            Normals::Tried(_) => [DVec3::ZERO; 2],
        };
        [self.vector, n0, n1]
    }

    /// What the start axes (the gap vector and the plane normals) prove at the pair's
    /// separation, given `by_axes`, [`axis_proof`] along [`axes`](Self::axes).
    fn start_axes_proof(&self, by_axes: AxisProof) -> AxisProof {
        match self.normals {
            Normals::Untried(_) => by_axes,
            Normals::Tried(by_normals) => by_axes.max(by_normals),
        }
    }
}

/// The state of a pair farther than the contact distance of `separation` at the start, from
/// the distance bounds alone: apart for good, apart for this motion, or apart until the time
/// the relative-motion bound gives (its narrow phase runs when the sweep gets there).
fn bounded_state(
    kind: CollisionKind,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    gap: Gap<'_>,
    separation: f64,
    slack: f64,
) -> Start {
    let contact = separation * 3f64.sqrt();
    if provably_apart(kind, gap.vector.length(), gap.reach, contact, slack) {
        return Start::Apart { separation };
    }
    let by_axes = axis_proof(kind, start, end, &gap.axes(), contact, slack);
    if by_axes == AxisProof::Hull {
        return Start::Apart { separation };
    }
    // A bound over the whole motion that holds however the corners stop proves the pair
    // apart for good; one that holds for this motion only (infinity included) leaves it live
    // without a queue entry, to be tested again if a vertex freezes.
    let tried = gap.start_axes_proof(by_axes);
    let free = contact_free_bound(kind, start, end, gap.vector, Some(tried), contact, slack);
    if free.time >= 1.0 && free.holds_when_frozen {
        return Start::Apart { separation };
    }
    let next = (free.time < 1.0).then_some(free);
    Start::Live { separation, next }
}

/// The vertices one freezing stopped: those of its pair that were still free.
#[derive(Clone, Copy, Default)]
struct Frozen {
    vertices: [u32; 4],
    count: usize,
}

impl Frozen {
    /// The stopped vertices, in the pair's order.
    fn as_slice(&self) -> &[u32] {
        &self.vertices[..self.count]
    }

    /// Whether no vertex was stopped.
    fn is_empty(&self) -> bool {
        self.count == 0
    }
}

/// The mutable state of the event loop.
struct EventLoop<'a> {
    motion: Motion<'a>,
    params: &'a SweepParams,
    pairs: Vec<Pair>,
    /// Separation of each live pair (NaN for dropped ones).
    separation: Vec<f64>,
    version: Vec<u32>,
    /// Last event that recomputed each pair (dedupes pairs touching several new vertices).
    stamp: Vec<u32>,
    /// Pairs never to be recomputed ([`Plan::Retired`]).
    retired: Vec<bool>,
    /// Pairs whose queued bound holds whatever freezes: an event touching them leaves
    /// them be until it comes up.
    steady: Vec<bool>,
    adjacency: VertexPairs,
    queue: Queue,
    /// Global time each vertex froze at (infinity = free).
    stop: Vec<f64>,
    /// The events in order, each with its unrounded global time and its (local) pair.
    events: Vec<(f64, u32, Collision)>,
    /// Whether the loop plans pairs in parallel (else the groups run in parallel).
    parallel: bool,
    /// Reused buffers: the pairs an event replans, and the plans of a replan or a batch. The
    /// loop allocates nothing per event: with two loops side by side, the threads' calls
    /// into the allocator slowed both loops (see [`Self::replan_touched`]).
    touched: Vec<u32>,
    plans: Vec<Plan>,
    queries: u64,
    /// Bounds taken again when they came up.
    refines: u64,
    /// Pairs recomputed because an event froze one of their vertices.
    recomputed: u64,
}

impl<'a> EventLoop<'a> {
    /// Sets up the queue from the initial states; `parallel` says whether the loop may use
    /// the threads.
    fn new(
        motion: Motion<'a>,
        params: &'a SweepParams,
        pairs: Vec<Pair>,
        starts: &[Start],
        parallel: bool,
    ) -> Self {
        let live: Vec<bool> = starts
            .iter()
            .map(|s| matches!(s, Start::Live { .. }))
            .collect();
        let mut initial = Vec::new();
        let mut separation = vec![f64::NAN; pairs.len()];
        let mut steady = vec![false; pairs.len()];
        for (index, start) in starts.iter().enumerate() {
            if let Start::Live {
                separation: s,
                next,
                ..
            } = *start
            {
                separation[index] = s;
                if let Some(next) = next {
                    steady[index] = next.holds_when_frozen;
                    initial.push(Entry {
                        time: next.time,
                        exact: false,
                        pair: index as u32,
                        version: 0,
                    });
                }
            }
        }
        let count = pairs.len();
        let vertex_count = motion.start.len();
        let mut state = Self {
            motion,
            params,
            adjacency: VertexPairs::build(vertex_count, &pairs, &live),
            pairs,
            separation,
            version: vec![0; count],
            stamp: vec![u32::MAX; count],
            retired: vec![false; count],
            steady,
            queue: Queue::new(initial, parallel),
            stop: vec![f64::INFINITY; vertex_count],
            events: Vec::new(),
            parallel,
            touched: Vec::new(),
            plans: Vec::new(),
            queries: 0,
            refines: 0,
            recomputed: 0,
        };
        state.freeze_contacts(starts);
        state
    }

    /// The events at time 0: each pair in contact at the start freezes its free vertices
    /// before the motion begins (an event for each pair that freezes one, in pair order).
    /// Nothing is planned again: the pairs were classified with those vertices standing
    /// still ([`sweep_pairs`]).
    fn freeze_contacts(&mut self, starts: &[Start]) {
        for (index, start) in starts.iter().enumerate() {
            if matches!(start, Start::Contact) {
                let pair = self.pairs[index];
                if !self.freeze(&pair, 0.0).is_empty() {
                    self.record(index as u32, &pair, 0.0);
                }
            }
        }
    }

    /// Pops events until the queue is empty.
    fn run(&mut self) {
        let batch_size = self.refine_batch_size();
        let mut batch = Vec::with_capacity(batch_size);
        loop {
            let event = self.next_refines(batch_size, &mut batch);
            if !batch.is_empty() {
                self.refine_batch(&batch);
                // The batch may have queued entries earlier than the event: look again.
                if let Some(event) = event {
                    self.queue.push(event);
                }
            } else if let Some(event) = event {
                self.resolve(event);
            } else {
                return;
            }
        }
    }

    /// How many bounds coming up [`Self::run`] takes together: a parallel batch
    /// ([`REFINE_BATCH_PER_THREAD`]) where it would be planned on the threads, else one.
    fn refine_batch_size(&self) -> usize {
        let batch = REFINE_BATCH_PER_THREAD * rayon::current_num_threads();
        if self.parallel && batch >= MIN_PARALLEL_PLANS {
            batch
        } else {
            1
        }
    }

    /// Pops the valid entries, earliest first, into `batch` (cleared first) while they are
    /// bounds coming up, up to `limit` of them; returns the event that stopped it, if one
    /// did. Stale entries (an older version of their pair) are dropped.
    fn next_refines(&mut self, limit: usize, batch: &mut Vec<Entry>) -> Option<Entry> {
        batch.clear();
        while batch.len() < limit {
            let entry = self.queue.pop()?;
            if entry.version != self.version[entry.pair as usize] {
                continue;
            }
            if entry.exact {
                return Some(entry);
            }
            batch.push(entry);
        }
        None
    }

    /// Freezes the free vertices of the event's pair and recomputes the pairs they touch.
    fn resolve(&mut self, entry: Entry) {
        let pair = self.pairs[entry.pair as usize];
        let time = entry.time.clamp(0.0, 1.0);
        let newly = self.freeze(&pair, time);
        if newly.is_empty() {
            return;
        }
        let event = self.record(entry.pair, &pair, time);
        let mut touched = std::mem::take(&mut self.touched);
        touched.clear();
        for &v in newly.as_slice() {
            for &index in self.adjacency.of(v) {
                let i = index as usize;
                if self.stamp[i] != event {
                    self.stamp[i] = event;
                    // Retired pairs are never recomputed; steady ones wait for their bound.
                    if !self.retired[i] && !self.steady[i] {
                        touched.push(index);
                    }
                }
            }
        }
        self.replan_touched(&touched, time);
        self.touched = touched;
    }

    /// Freezes the free vertices of `pair` at `time`; returns them.
    fn freeze(&mut self, pair: &Pair, time: f64) -> Frozen {
        let mut newly = Frozen::default();
        for v in pair.vertices {
            if self.stop[v as usize].is_infinite() {
                self.stop[v as usize] = time;
                newly.vertices[newly.count] = v;
                newly.count += 1;
            }
        }
        newly
    }

    /// Records the event of pair `index` at `time`; returns its number.
    fn record(&mut self, index: u32, pair: &Pair, time: f64) -> u32 {
        let event = self.events.len() as u32;
        let collision = Collision {
            kind: pair.kind,
            vertices: pair.vertices,
            time: time as f32,
        };
        self.events.push((time, index, collision));
        event
    }

    /// Recomputes the pairs `touched` (distinct, none retired or steady: a steady pair's
    /// bound still holds, and it is replanned when that comes up) over the motion left after
    /// `time`, their queue entries so far made stale.
    ///
    /// Nothing here allocates: the plans go into a reused buffer. Two loops side by side at
    /// MakeHuman's fists each took 15-24 ms instead of 9.2 in many runs while each event
    /// and bound allocated small vectors (two processes running the same loops at once
    /// did not slow each other; one process with `MALLOC_ARENA_MAX=1` was slower in every
    /// round).
    fn replan_touched(&mut self, touched: &[u32], time: f64) {
        for &index in touched {
            self.version[index as usize] += 1;
        }
        self.recomputed += touched.len() as u64;
        // The touched pairs are independent of each other: plan them in parallel.
        let mut plans = std::mem::take(&mut self.plans);
        self.plan_all(touched, |&index| self.replan(index, time), &mut plans);
        for (&index, &plan) in touched.iter().zip(&plans) {
            self.follow(index, plan);
        }
        self.plans = plans;
    }

    /// `plan` of every item into `plans` (cleared first), in parallel if this loop may use
    /// the threads and there are enough of them to pay for waking the other threads.
    fn plan_all<T: Sync>(
        &self,
        items: &[T],
        plan: impl Fn(&T) -> Plan + Sync + Send,
        plans: &mut Vec<Plan>,
    ) {
        plans.clear();
        if self.parallel && items.len() >= MIN_PARALLEL_PLANS {
            items.par_iter().map(plan).collect_into_vec(plans);
        } else {
            plans.extend(items.iter().map(plan));
        }
    }

    /// Queues what `plan` says pair `index` does next.
    fn follow(&mut self, index: u32, plan: Plan) {
        self.steady[index as usize] = matches!(
            plan,
            Plan::Bound {
                holds_when_frozen: true,
                ..
            }
        );
        match plan {
            Plan::Idle => {}
            Plan::Retired => self.retired[index as usize] = true,
            Plan::Bound { at, .. } => self.push(index, at, false),
            Plan::Hit(at) => {
                self.queries += 1;
                self.push(index, at, true);
            }
            Plan::Miss => self.queries += 1,
        }
    }

    /// What pair `index` does over the motion left after global time `now`.
    fn replan(&self, index: u32, now: f64) -> Plan {
        let i = index as usize;
        let pair = self.pairs[i];
        let all_frozen = pair
            .vertices
            .iter()
            .all(|&v| self.stop[v as usize].is_finite());
        let remaining = 1.0 - now;
        if all_frozen || remaining <= 0.0 {
            return Plan::Retired; // Nothing of it moves any more.
        }
        let start = pair.vertices.map(|v| self.position(v, now));
        let end = pair.vertices.map(|v| self.position(v, 1.0));
        let separation = self.separation[i];
        let contact = separation * 3f64.sqrt();
        let (p, q) = closest_points(pair.kind, &start);
        // Every later motion keeps each corner on its segment from `start` to `end`.
        let travel: [f64; 4] = std::array::from_fn(|k| (end[k] - start[k]).length());
        let slack = self.params.slack;
        let [n0, n1] = plane_normals(pair.kind, &start, &end);
        if provably_apart(pair.kind, (p - q).length(), &travel, contact, slack) {
            return Plan::Retired;
        }
        let tried = axis_proof(pair.kind, &start, &end, &[p - q, n0, n1], contact, slack);
        if tried == AxisProof::Hull {
            return Plan::Retired;
        }
        let bound = contact_free_bound(pair.kind, &start, &end, p - q, Some(tried), contact, slack);
        let free = bound.time;
        if free >= 1.0 && bound.holds_when_frozen {
            Plan::Retired
        } else if free >= 1.0 {
            Plan::Idle
        } else if free * remaining >= MIN_BOUND_STEP {
            Plan::Bound {
                at: now + free * remaining,
                holds_when_frozen: bound.holds_when_frozen,
            }
        } else {
            let result = pair.ccd(start, end, &options(self.params, separation));
            if result.hit {
                Plan::Hit(now + result.toi * remaining)
            } else {
                Plan::Miss
            }
        }
    }

    /// Bounds came up for the pairs of `batch` (earliest first): their distance bounds are
    /// taken again from there (conservative advancement), and a pair's narrow phase runs
    /// only once they stop gaining ground. The pairs are planned in parallel; since only an
    /// event changes what a plan sees, the plans are those of taking the entries one by one,
    /// up to the first entry at or after an entry queued by an earlier one (a time of impact,
    /// or a bound that may lead to one): that entry and the rest go back to the queue, to be
    /// taken in their turn.
    fn refine_batch(&mut self, batch: &[Entry]) {
        let mut plans = std::mem::take(&mut self.plans);
        let replan = |entry: &Entry| self.replan(entry.pair, entry.time.clamp(0.0, 1.0));
        self.plan_all(batch, replan, &mut plans);
        let mut earliest_new = f64::INFINITY;
        for (entry, &plan) in batch.iter().zip(&plans) {
            if entry.time >= earliest_new {
                self.queue.push(*entry);
                continue;
            }
            self.refines += 1;
            if let Plan::Hit(at) | Plan::Bound { at, .. } = plan {
                earliest_new = earliest_new.min(at);
            }
            self.follow(entry.pair, plan);
        }
        self.plans = plans;
    }

    /// Queues pair `index` at global `time` with its current version.
    fn push(&mut self, index: u32, time: f64, exact: bool) {
        self.queue.push(Entry {
            time,
            exact,
            pair: index,
            version: self.version[index as usize],
        });
    }

    /// Where vertex `v` is at global time `t` under the current freezing.
    fn position(&self, v: u32, t: f64) -> DVec3 {
        let v = v as usize;
        point_at(
            self.motion.start[v],
            self.motion.end[v],
            t.min(self.stop[v]),
        )
    }
}

/// The point a fraction `t` along the motion from `start` to `end` (exactly `end` at 1).
pub fn point_at(start: DVec3, end: DVec3, t: f64) -> DVec3 {
    if t >= 1.0 {
        end
    } else {
        start + (end - start) * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    /// Four corners around the origin, spread by `scale`.
    fn corners_near(rng: &mut Lcg, scale: f64) -> Vec<DVec3> {
        (0..4)
            .map(|_| DVec3::new(rng.unit(), rng.unit(), rng.unit()) * scale - scale / 2.0)
            .collect()
    }

    #[test]
    fn the_start_contact_test_agrees_with_the_distance() {
        let mut rng = Lcg(20261219);
        let contact = 1e-3;
        let mut found = [0usize; 2];
        for i in 0..20_000 {
            let kind = if i % 2 == 0 {
                CollisionKind::VertexFace
            } else {
                CollisionKind::EdgeEdge
            };
            // Small elements a little apart, so both answers occur.
            let mut points = corners_near(&mut rng, 4e-3);
            let shift = DVec3::new(rng.unit(), rng.unit(), rng.unit()) * 3e-3;
            for p in &mut points[kind.first_corners()..] {
                *p += shift;
            }
            let pair = Pair {
                kind,
                vertices: [0, 1, 2, 3],
            };
            let x: [DVec3; 4] = std::array::from_fn(|k| points[k]);
            let (p, q) = closest_points(kind, &x);
            let expected = (p - q).length() <= contact;
            assert_eq!(touches_at_start(&points, &pair, contact), expected, "{x:?}");
            found[usize::from(expected)] += 1;
        }
        assert!(found.iter().all(|&n| n > 1000), "{found:?}");
    }

    #[test]
    fn held_ends_keep_the_vertices_of_touching_pairs_at_their_start() {
        let start: Vec<DVec3> = (0..6).map(|i| DVec3::splat(i as f64)).collect();
        let end: Vec<DVec3> = start.iter().map(|p| *p + 1.0).collect();
        let mesh = SweptMesh {
            start: &start,
            end: &end,
            triangles: &[],
            edges: &[],
            incidence: None,
            layout: None,
        };
        let pair = |vertices| Pair {
            kind: CollisionKind::VertexFace,
            vertices,
        };
        let pairs = [pair([0, 1, 2, 3]), pair([2, 3, 4, 5])];
        assert!(held_ends(&mesh, &pairs, &[false, false]).is_none());
        let held = held_ends(&mesh, &pairs, &[true, false]).unwrap();
        assert_eq!(&held[..4], &start[..4]);
        assert_eq!(&held[4..], &end[4..]);
    }
}
