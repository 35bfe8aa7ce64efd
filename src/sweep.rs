//! The event-driven sweep that scales delta vectors so the surface never passes through
//! itself (DESIGN section 3, the paper's section 4).
//!
//! OWNER: sweep helper (issue 4). Interface fixed by the skeleton; the deformer calls it.

use glam::Vec3;

use crate::deformer::EvaluationReport;
use crate::error::Result;
use crate::settings::CollisionSettings;
use crate::topology::Topology;

/// Which elements a collision event involved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CollisionKind {
    /// `vertices[0]` against triangle `vertices[1..4]`.
    VertexFace,
    /// Edge `vertices[0..2]` against edge `vertices[2..4]`.
    EdgeEdge,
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

/// Bind-time state of collision resolution plus the buffers it reuses every evaluation.
#[derive(Debug, Default)]
pub struct CollisionResolver {
    delta_scales: Vec<f32>,
    collisions: Vec<Collision>,
}

impl CollisionResolver {
    /// Prepares resolution for a bound mesh: finds the pairs that already intersect in the
    /// rest mesh (excluded later), sizes buffers, converts relative settings to distances.
    pub fn new(topology: &Topology, settings: &CollisionSettings) -> Result<Self> {
        let _ = settings;
        Ok(Self {
            delta_scales: vec![1.0; topology.vertex_count()],
            collisions: Vec::new(),
        })
    }

    /// Resolves one evaluation. `mush` is the smoothed deformed mesh (welded ids),
    /// `positions` holds the full Delta Mush result on entry and the resolved positions on
    /// return. Fills the collision fields of `report`.
    pub fn resolve(
        &mut self,
        topology: &Topology,
        mush: &[Vec3],
        positions: &mut [Vec3],
        report: &mut EvaluationReport,
    ) {
        // Placeholder until issue 4 lands: leaves the Delta Mush result unchanged.
        let _ = (topology, mush, positions, report);
    }

    /// Per welded vertex delta scale a_i of the last evaluation (1 = full delta).
    pub fn delta_scales(&self) -> &[f32] {
        &self.delta_scales
    }

    /// The events of the last evaluation, in the order they were resolved.
    pub fn collisions(&self) -> &[Collision] {
        &self.collisions
    }
}
