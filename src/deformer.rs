//! The deformer: holds the rest mesh and its topology, binds (rest mush, frames, deltas) and
//! evaluates poses with buffers it reuses, so evaluation allocates nothing once warmed up.
//!
//! Everything runs on welded vertices (see [`crate::topology`]): skinning uses each welded
//! vertex's representative input vertex's influences, and the result of a welded vertex is
//! written to all of its input vertices. With `thread_count` 1 evaluation runs on the calling
//! thread only; 0 uses rayon's global pool; any other count a pool the deformer owns.

use std::time::Instant;

use glam::{Affine3A, Mat4, Vec3, Vec3A};

use crate::error::{Error, ErrorKind, Result};
use crate::frames::FrameBuilder;
use crate::parallel::for_each_chunk;
use crate::settings::{Settings, SkinningMethod};
use crate::skinning::{DualQuat, Influences, Skin, skinning_matrices};
use crate::smoothing::SmoothingOperator;
use crate::sweep::{Collision, CollisionResolver};
use crate::topology::{FaceList, Topology, bbox_diagonal};

/// Timings and collision figures of the last evaluation (what `dm_collision_report` holds).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EvaluationReport {
    /// Collision events resolved by the sweep.
    pub event_count: u64,
    /// Vertices frozen short of a contact.
    pub frozen_vertex_count: u64,
    /// Smallest per-vertex delta scale (1 when nothing collided).
    pub min_delta_scale: f32,
    /// Candidate pairs from the broad phase.
    pub candidate_pair_count: u64,
    /// Candidates excluded because every face pair they could change intersects at rest.
    pub excluded_pair_count: u64,
    /// Pairs in contact in the mush (t = 0), closer than a sixteenth of the minimum
    /// separation: their vertices keep the mush position (delta scale 0).
    pub mush_contact_count: u64,
    /// Milliseconds spent skinning.
    pub skinning_ms: f64,
    /// Milliseconds spent smoothing and restoring deltas.
    pub smoothing_ms: f64,
    /// Milliseconds spent resolving collisions (broad phase, narrow phase, events).
    pub collision_ms: f64,
}

impl EvaluationReport {
    /// The report of an evaluation before anything ran: no events, full deltas.
    fn fresh() -> Self {
        Self {
            min_delta_scale: 1.0,
            ..Default::default()
        }
    }
}

/// Where evaluation work runs.
enum Threads {
    /// On the calling thread only: the per-vertex loops run there unsplit, and the code
    /// that splits work with rayon itself (collision resolution) runs in this one-thread pool.
    Caller(rayon::ThreadPool),
    /// On rayon's global pool.
    Global,
    /// On a pool owned by the deformer.
    Pool(rayon::ThreadPool),
}

impl Threads {
    /// Threads for a `thread_count` setting (0 = global pool, 1 = the caller's thread).
    fn new(thread_count: u32) -> Result<Self> {
        let pool = |n: u32| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n as usize)
                .build()
                .map_err(|e| Error::new(ErrorKind::Internal, format!("thread pool of {n}: {e}")))
        };
        match thread_count {
            0 => Ok(Self::Global),
            1 => pool(1).map(Self::Caller),
            n => pool(n).map(Self::Pool),
        }
    }

    /// Whether work should be split (more than one thread is available).
    fn parallel(&self) -> bool {
        match self {
            Self::Caller(_) => false,
            Self::Global => rayon::current_num_threads() > 1,
            Self::Pool(pool) => pool.current_num_threads() > 1,
        }
    }

    /// Runs the per-vertex loops `f` where they belong (inside the owned pool, if any).
    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match self {
            Self::Pool(pool) => pool.install(f),
            _ => f(),
        }
    }

    /// Runs `f`, which splits its work with rayon itself, on the deformer's threads: the owned
    /// pool, the one-thread pool of [`Threads::Caller`], or the global pool.
    fn install_rayon<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match self {
            Self::Pool(pool) | Self::Caller(pool) => pool.install(f),
            Self::Global => f(),
        }
    }
}

/// Per-bone buffers of skinning, sized when the skin is set.
struct SkinState {
    skin: Skin,
    /// Influences of each welded vertex (its representative's).
    influences: Influences,
    matrices: Vec<Affine3A>,
    dual_quats: Vec<DualQuat>,
}

/// Everything `bind` precomputes, and the buffers evaluation reuses.
struct Bound {
    settings: Settings,
    threads: Threads,
    smoothing: SmoothingOperator,
    frames: FrameBuilder,
    deltas: Vec<Vec3A>,
    resolver: Option<CollisionResolver>,
    ones: Vec<f32>,
    skinned: Vec<Vec3A>,
    scratch: Vec<Vec3A>,
    mush: Vec<Vec3A>,
    /// The mush as the collision resolver takes it (filled only when it runs).
    mush_points: Vec<Vec3>,
    positions: Vec<Vec3>,
    /// The longest rest point and the longest delta (Euclidean lengths), for
    /// [`pose_may_overflow`].
    rest_reach: (f32, f32),
}

/// A Delta Mush deformer for one rest mesh.
pub struct Deformer {
    topology: Topology,
    rest: Vec<Vec3A>,
    bbox_diagonal: f32,
    skin: Option<SkinState>,
    bound: Option<Bound>,
    report: EvaluationReport,
    /// Skinned welded points of [`Deformer::skin_only`].
    skin_only: Vec<Vec3A>,
}

impl Deformer {
    /// Creates a deformer for a rest mesh: input vertices, faces, weld tolerance (fraction of
    /// the bounding-box diagonal; negative = no welding).
    pub fn new(positions: &[Vec3], faces: FaceList<'_>, weld_tolerance: f32) -> Result<Self> {
        let topology = Topology::build(positions, faces, weld_tolerance)?;
        Ok(Self {
            rest: topology.positions.iter().map(|&p| p.into()).collect(),
            bbox_diagonal: bbox_diagonal(positions),
            topology,
            skin: None,
            bound: None,
            report: EvaluationReport::fresh(),
            skin_only: Vec::new(),
        })
    }

    /// The welded topology of the rest mesh.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Number of input vertices (the length of every per-vertex buffer).
    pub fn input_vertex_count(&self) -> usize {
        self.topology.weld_map.len()
    }

    /// The length of the rest mesh's bounding-box diagonal (relative settings scale by it).
    pub fn bbox_diagonal(&self) -> f32 {
        self.bbox_diagonal
    }

    /// Sets (or replaces) the skin; the deformer must be bound again afterwards. The skin
    /// must cover every input vertex.
    pub fn set_skin(&mut self, skin: Skin) -> Result<()> {
        if skin.vertex_count() != self.input_vertex_count() {
            return Err(Error::count_mismatch(format!(
                "the skin has {} vertices, the mesh {}",
                skin.vertex_count(),
                self.input_vertex_count()
            )));
        }
        let influences = skin.influences_of(&self.topology.representatives);
        self.skin = Some(SkinState {
            influences,
            matrices: vec![Affine3A::IDENTITY; skin.bone_count],
            dual_quats: vec![DualQuat::from_affine(&Affine3A::IDENTITY); skin.bone_count],
            skin,
        });
        self.bound = None;
        Ok(())
    }

    /// The skin, if one was set.
    pub fn skin(&self) -> Option<&Skin> {
        self.skin.as_ref().map(|s| &s.skin)
    }

    /// Precomputes the smoothing operator, the rest mush, frames and deltas for `settings`.
    /// A skin is not needed to bind (only [`Deformer::evaluate`] needs one). On failure the
    /// deformer is left unbound.
    pub fn bind(&mut self, settings: &Settings) -> Result<()> {
        // Keep the previous thread pool when the thread count is unchanged.
        let threads = match self.bound.take() {
            Some(previous) if previous.settings.thread_count == settings.thread_count => {
                previous.threads
            }
            _ => Threads::new(settings.thread_count)?,
        };
        let smoothing = SmoothingOperator::new(&self.topology, &settings.smoothing)?;
        let frames = FrameBuilder::new(&self.topology);
        let resolver = settings
            .collisions
            .enabled
            .then(|| CollisionResolver::new(&self.topology, &settings.collisions))
            .transpose()?;
        let n = self.topology.vertex_count();
        let mut bound = Bound {
            settings: settings.clone(),
            threads,
            smoothing,
            frames,
            deltas: vec![Vec3A::ZERO; n],
            resolver,
            ones: vec![1.0; n],
            skinned: vec![Vec3A::ZERO; n],
            scratch: vec![Vec3A::ZERO; n],
            mush: vec![Vec3A::ZERO; n],
            mush_points: vec![Vec3::ZERO; n],
            positions: self.topology.positions.clone(),
            rest_reach: (0.0, 0.0),
        };
        bound.bind_deltas(&self.rest);
        let longest = |points: &[Vec3A]| points.iter().fold(0.0, |l: f32, p| l.max(p.length()));
        bound.rest_reach = (longest(&self.rest), longest(&bound.deltas));
        self.bound = Some(bound);
        self.report = EvaluationReport::fresh();
        Ok(())
    }

    /// Whether [`Deformer::bind`] has succeeded since the last change of mesh or skin.
    pub fn is_bound(&self) -> bool {
        self.bound.is_some()
    }

    /// The settings of the last successful bind.
    pub fn settings(&self) -> Option<&Settings> {
        self.bound.as_ref().map(|b| &b.settings)
    }

    /// Evaluates a pose from joint world matrices (skinning matrix = world * inverse bind),
    /// writing one position per input vertex into `out`. A pose of finite matrices that
    /// makes a position overflow single precision is an [`ErrorKind::NonFinite`] error and
    /// leaves `out` as it was (the result is scanned only when the matrices' norms allow an
    /// overflow, so real poses pay nothing for it).
    pub fn evaluate(&mut self, bone_world: &[Mat4], out: &mut [Vec3]) -> Result<()> {
        let bound = self.bound.as_mut().ok_or_else(not_bound)?;
        let skin = self.skin.as_mut().ok_or_else(no_skin)?;
        check_pose(skin, bone_world)?;
        check_output(out, self.topology.weld_map.len())?;
        let start = Instant::now();
        let method = bound.settings.skinning;
        let parallel = bound.threads.parallel();
        let (rest, skinned) = (&self.rest, &mut bound.skinned);
        bound
            .threads
            .install(|| skin_welded(skin, method, bone_world, rest, skinned, parallel));
        self.report = EvaluationReport::fresh();
        self.report.skinning_ms = elapsed_ms(start);
        let scan = pose_may_overflow(&skin.matrices, bound.rest_reach);
        bound.finish(&self.topology, out, &mut self.report, scan)
    }

    /// Evaluates from points already deformed by the host (one per input vertex; welded
    /// duplicates take their representative's point). Finite points so large that the
    /// smoothing or the restored deltas overflow single precision are an
    /// [`ErrorKind::NonFinite`] error, and `out` is left as it was.
    pub fn evaluate_points(&mut self, deformed: &[Vec3], out: &mut [Vec3]) -> Result<()> {
        let bound = self.bound.as_mut().ok_or_else(not_bound)?;
        let n = self.topology.weld_map.len();
        if deformed.len() != n {
            return Err(Error::count_mismatch(format!(
                "{} deformed points for {n} input vertices",
                deformed.len()
            )));
        }
        check_output(out, n)?;
        crate::error::check_finite_points(deformed, "deformed_points")?;
        let start = Instant::now();
        let reps = &self.topology.representatives;
        for (s, &r) in bound.skinned.iter_mut().zip(reps) {
            *s = deformed[r as usize].into();
        }
        self.report = EvaluationReport::fresh();
        self.report.skinning_ms = elapsed_ms(start);
        // Finite points can be as large as the type allows: the result is always checked.
        bound.finish(&self.topology, out, &mut self.report, true)
    }

    /// Plain skinning without Delta Mush (for comparisons): skins the welded vertices with
    /// `method` and writes one position per input vertex. Needs a skin, not a bind; runs on
    /// the calling thread.
    pub fn skin_only(
        &mut self,
        method: SkinningMethod,
        bone_world: &[Mat4],
        out: &mut [Vec3],
    ) -> Result<()> {
        let skin = self.skin.as_mut().ok_or_else(no_skin)?;
        check_pose(skin, bone_world)?;
        check_output(out, self.topology.weld_map.len())?;
        self.skin_only.resize(self.rest.len(), Vec3A::ZERO);
        skin_welded(
            skin,
            method,
            bone_world,
            &self.rest,
            &mut self.skin_only,
            false,
        );
        for (o, &w) in out.iter_mut().zip(&self.topology.weld_map) {
            *o = self.skin_only[w as usize].into();
        }
        Ok(())
    }

    /// Figures of the last evaluation.
    pub fn report(&self) -> &EvaluationReport {
        &self.report
    }

    /// Result of the last evaluation per welded vertex (the rest pose before any evaluation;
    /// empty before bind).
    pub fn welded_positions(&self) -> &[Vec3] {
        self.bound.as_ref().map_or(&[], |b| &b.positions)
    }

    /// The smoothed deformed mesh (mush) of the last evaluation per welded vertex (the rest
    /// mush right after bind; empty before bind).
    pub fn welded_mush(&self) -> &[Vec3A] {
        self.bound.as_ref().map_or(&[], |b| &b.mush)
    }

    /// Per welded vertex delta scale of the last evaluation (all 1 without collision
    /// resolution; empty before bind).
    pub fn delta_scales(&self) -> &[f32] {
        match &self.bound {
            None => &[],
            Some(Bound {
                resolver: Some(r), ..
            }) => r.delta_scales(),
            Some(b) => &b.ones,
        }
    }

    /// The collision events of the last evaluation (empty without collision resolution).
    pub fn collisions(&self) -> &[Collision] {
        match &self.bound {
            Some(Bound {
                resolver: Some(r), ..
            }) => r.collisions(),
            _ => &[],
        }
    }
}

impl Bound {
    /// The rest mush and the deltas of the rest mesh in its frames.
    fn bind_deltas(&mut self, rest: &[Vec3A]) {
        let parallel = self.threads.parallel();
        let iterations = self.settings.smoothing.iterations;
        let (smoothing, frames) = (&self.smoothing, &self.frames);
        let (mush, scratch, deltas) = (&mut self.mush, &mut self.scratch, &mut self.deltas);
        self.threads.install(|| {
            smoothing.smooth(rest, mush, scratch, iterations, parallel);
            frames.deltas(rest, mush, deltas, parallel);
        });
    }

    /// Mush, restore, resolve collisions and write every input vertex, from `self.skinned`.
    /// With `scan` (the pose may overflow single precision), a result that is not finite is
    /// an error, and `out` is left as it was.
    fn finish(
        &mut self,
        topology: &Topology,
        out: &mut [Vec3],
        report: &mut EvaluationReport,
        scan: bool,
    ) -> Result<()> {
        let start = Instant::now();
        let parallel = self.threads.parallel();
        let iterations = self.settings.smoothing.iterations;
        let Bound {
            threads,
            smoothing,
            frames,
            deltas,
            skinned,
            scratch,
            mush,
            mush_points,
            positions,
            resolver,
            ..
        } = self;
        threads.install(|| {
            smoothing.smooth(skinned, mush, scratch, iterations, parallel);
            frames.restore(mush, deltas, positions, parallel);
        });
        report.smoothing_ms = elapsed_ms(start);
        if scan {
            check_finite_result(positions)?;
        }
        if let Some(resolver) = resolver {
            let start = Instant::now();
            threads.install(|| {
                for_each_chunk(parallel, mush_points, |first, chunk| {
                    for (m, &s) in chunk.iter_mut().zip(&mush[first..]) {
                        *m = s.into();
                    }
                })
            });
            threads.install_rayon(|| resolver.resolve(topology, mush_points, positions, report));
            report.collision_ms = elapsed_ms(start);
        }
        let weld_map = &topology.weld_map;
        threads.install(|| {
            for_each_chunk(parallel, out, |first, chunk| {
                for (o, &w) in chunk.iter_mut().zip(&weld_map[first..]) {
                    *o = positions[w as usize];
                }
            })
        });
        Ok(())
    }
}

/// Evaluated positions no longer than this stay finite through every stage: smoothing's
/// neighbour sums and means, and restoring (a frame whose cross products overflow falls back
/// to a finite one), with eight orders of magnitude to spare below `f32::MAX`.
const SAFE_REACH: f32 = 1e30;

/// Whether the skinning `matrices` may take some evaluated position beyond [`SAFE_REACH`],
/// given `(rest, delta)`, the longest rest point and the longest delta: then the result is
/// scanned ([`check_finite_result`]). An O(bones) bound, so that real poses cost no scan.
///
/// A linear-blend point is a convex combination (weights are non-negative and sum to 1) of
/// `A_j r + t_j`, no longer than `|A_j|_F |r| + |t_j|`; a dual-quaternion point is `r`
/// rotated plus the blend's translation, the weighted translations divided by the blend's
/// real length, which is at least 1e-6 (else one bone's transform is used); an unweighted
/// point stays `r`. Smoothing takes means with non-negative weights (no coordinate leaves
/// the skinned points' range, so no point grows beyond `sqrt(3)` times the longest) and
/// restoring adds a frame (orthonormal) times a delta.
fn pose_may_overflow(matrices: &[Affine3A], (rest, delta): (f32, f32)) -> bool {
    // False for NaN as well (an infinite norm times a zero length): such a pose is scanned.
    let within = |length: f32| length < SAFE_REACH;
    !within(rest + delta)
        || matrices.iter().any(|m| {
            let linear = m.matrix3;
            let norm = (linear.x_axis.length_squared()
                + linear.y_axis.length_squared()
                + linear.z_axis.length_squared())
            .sqrt();
            !within((norm + 1.0) * rest + 1e6 * m.translation.length() + delta)
        })
}

/// Finite matrices or points can still be too large for single precision: the skinned,
/// smoothed or restored positions then overflow to infinity or NaN. Such a result is an
/// error rather than output ([`crate::error::check_finite_points`], with the reason added).
fn check_finite_result(positions: &[Vec3]) -> Result<()> {
    crate::error::check_finite_points(positions, "welded_result").map_err(|error| {
        Error::non_finite(format!(
            "{}: the pose's matrices or points are finite but too large for single precision \
             once skinned and smoothed; nothing was written",
            error.message
        ))
    })
}

/// Skins the welded rest points with the current pose into `skinned`.
fn skin_welded(
    skin: &mut SkinState,
    method: SkinningMethod,
    bone_world: &[Mat4],
    rest: &[Vec3A],
    skinned: &mut [Vec3A],
    parallel: bool,
) {
    skinning_matrices(bone_world, &skin.skin.inverse_bind, &mut skin.matrices);
    let influences = &skin.influences;
    match method {
        SkinningMethod::LinearBlend => {
            let matrices = &skin.matrices;
            for_each_chunk(parallel, skinned, |first, chunk| {
                influences.linear_blend(matrices, &rest[first..], first, chunk)
            });
        }
        SkinningMethod::DualQuaternion => {
            for (q, m) in skin.dual_quats.iter_mut().zip(&skin.matrices) {
                *q = DualQuat::from_affine(m);
            }
            let bones = &skin.dual_quats;
            for_each_chunk(parallel, skinned, |first, chunk| {
                influences.dual_quaternion(bones, &rest[first..], first, chunk)
            });
        }
    }
}

/// The pose must have one finite matrix per bone of the skin.
fn check_pose(skin: &SkinState, bone_world: &[Mat4]) -> Result<()> {
    if bone_world.len() != skin.skin.bone_count {
        return Err(Error::new(
            ErrorKind::BoneCountMismatch,
            format!(
                "{} bone matrices for a skin of {} bones",
                bone_world.len(),
                skin.skin.bone_count
            ),
        ));
    }
    match bone_world.iter().position(|m| !m.is_finite()) {
        None => Ok(()),
        Some(j) => Err(Error::non_finite(format!(
            "bone_matrices[{j}] is not finite"
        ))),
    }
}

/// The output buffer must have one entry per input vertex.
fn check_output(out: &[Vec3], input_vertices: usize) -> Result<()> {
    if out.len() == input_vertices {
        return Ok(());
    }
    Err(Error::count_mismatch(format!(
        "output has room for {} positions, the mesh has {input_vertices} input vertices",
        out.len()
    )))
}

fn not_bound() -> Error {
    Error::new(
        ErrorKind::NotBound,
        "the deformer is not bound: call bind first",
    )
}

fn no_skin() -> Error {
    Error::new(
        ErrorKind::NoSkin,
        "the deformer has no skin: call set_skin first",
    )
}

fn elapsed_ms(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests;
