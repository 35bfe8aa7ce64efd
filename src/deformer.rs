//! The deformer: holds the rest mesh and its topology, binds (rest mush, frames, deltas) and
//! evaluates poses with buffers it reuses, so evaluation allocates nothing once warmed up.
//!
//! OWNER: core helper. Public interface fixed by the skeleton (the C API calls it).

use glam::{Mat4, Vec3};

use crate::error::Result;
use crate::settings::Settings;
use crate::skinning::Skin;
use crate::topology::{FaceList, Topology};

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
    /// Pairs excluded because they already intersect in the rest mesh.
    pub excluded_pair_count: u64,
    /// Pairs already in contact in the mush (t = 0): the mush itself intersects there.
    pub mush_contact_count: u64,
    /// Milliseconds spent skinning.
    pub skinning_ms: f64,
    /// Milliseconds spent smoothing and restoring deltas.
    pub smoothing_ms: f64,
    /// Milliseconds spent resolving collisions (broad phase, narrow phase, events).
    pub collision_ms: f64,
}

/// A Delta Mush deformer for one rest mesh.
pub struct Deformer {
    topology: Topology,
}

impl Deformer {
    /// Creates a deformer for a rest mesh: input vertices, faces, weld tolerance (fraction of
    /// the bounding-box diagonal; negative = no welding).
    pub fn new(positions: &[Vec3], faces: FaceList<'_>, weld_tolerance: f32) -> Result<Self> {
        let topology = Topology::build(positions, faces, weld_tolerance)?;
        Ok(Self { topology })
    }

    /// The welded topology of the rest mesh.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Number of input vertices (the length of every per-vertex buffer).
    pub fn input_vertex_count(&self) -> usize {
        self.topology.weld_map.len()
    }

    /// Sets (or replaces) the skin; the deformer must be bound again afterwards.
    pub fn set_skin(&mut self, skin: Skin) -> Result<()> {
        let _ = skin;
        todo!("core helper")
    }

    /// The skin, if one was set.
    pub fn skin(&self) -> Option<&Skin> {
        todo!("core helper")
    }

    /// Precomputes the smoothing operator, the rest mush, frames and deltas for `settings`.
    pub fn bind(&mut self, settings: &Settings) -> Result<()> {
        let _ = settings;
        todo!("core helper")
    }

    /// Whether [`Deformer::bind`] has succeeded since the last change of mesh or skin.
    pub fn is_bound(&self) -> bool {
        todo!("core helper")
    }

    /// Evaluates a pose from joint world matrices (skinning matrix = world * inverse bind),
    /// writing one position per input vertex into `out`.
    pub fn evaluate(&mut self, bone_world: &[Mat4], out: &mut [Vec3]) -> Result<()> {
        let _ = (bone_world, out);
        todo!("core helper")
    }

    /// Evaluates from points already deformed by the host (one per input vertex).
    pub fn evaluate_points(&mut self, deformed: &[Vec3], out: &mut [Vec3]) -> Result<()> {
        let _ = (deformed, out);
        todo!("core helper")
    }

    /// Figures of the last evaluation.
    pub fn report(&self) -> &EvaluationReport {
        todo!("core helper")
    }

    /// Per welded vertex delta scales of the last evaluation (1 = full delta).
    pub fn delta_scales(&self) -> &[f32] {
        todo!("core helper")
    }

    /// Collision events of the last evaluation.
    pub fn collisions(&self) -> &[crate::sweep::Collision] {
        todo!("core helper")
    }
}
