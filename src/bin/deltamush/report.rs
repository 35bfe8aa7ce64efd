//! The JSON report of a bake. The names `frames`, `time`, `intersections` (`skinning`,
//! `delta_mush`, `result`), `events` and `milliseconds` are fixed; the others are extra.

use serde::Serialize;

use crate::evaluate::{Frame, StageCounts};

/// One frame of the report.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct FrameReport {
    /// Animation time in seconds.
    pub time: f64,
    /// Intersecting face pairs per stage, counted on the welded mesh.
    pub intersections: StageCounts,
    /// Collision events resolved by the sweep.
    pub events: u64,
    /// Wall time of the output deformer's evaluation.
    pub milliseconds: f64,
    /// Vertices frozen short of a contact.
    pub frozen_vertices: u64,
    /// Smallest delta scale (1 when nothing collided).
    pub min_delta_scale: f32,
    /// Candidate pairs from the broad phase.
    pub candidate_pairs: u64,
    /// Pairs excluded because they intersect in the rest mesh.
    pub excluded_pairs: u64,
    /// Pairs already in contact in the mush.
    pub mush_contacts: u64,
    /// Time in skinning, smoothing and collision resolution (ms).
    pub skinning_ms: f64,
    /// See `skinning_ms`.
    pub smoothing_ms: f64,
    /// See `skinning_ms`.
    pub collision_ms: f64,
}

impl From<&Frame> for FrameReport {
    fn from(frame: &Frame) -> Self {
        let r = &frame.report;
        Self {
            time: frame.time,
            intersections: frame.counts,
            events: r.event_count,
            milliseconds: frame.milliseconds,
            frozen_vertices: r.frozen_vertex_count,
            min_delta_scale: r.min_delta_scale,
            candidate_pairs: r.candidate_pair_count,
            excluded_pairs: r.excluded_pair_count,
            mush_contacts: r.mush_contact_count,
            skinning_ms: r.skinning_ms,
            smoothing_ms: r.smoothing_ms,
            collision_ms: r.collision_ms,
        }
    }
}

/// Settings the bake ran with.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct ReportSettings {
    /// Smoothing iterations (0 with `--no-mush`).
    pub iterations: u32,
    /// Whether self-intersections were resolved.
    pub collisions: bool,
    /// Gap kept between colliding elements (fraction of the bounding-box diagonal).
    pub min_separation: f32,
    /// Weld tolerance (fraction of the bounding-box diagonal).
    pub weld_tolerance: f32,
    /// Sampling rate (frames per second), `null` for explicit `--pose` times.
    pub fps: Option<f64>,
}

/// The whole report.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Report {
    /// The input file.
    pub input: String,
    /// The baked animation's name (or index), `null` for the rest pose.
    pub animation: Option<String>,
    /// Settings used.
    pub settings: ReportSettings,
    /// Input vertices (all skinned primitives).
    pub vertices: usize,
    /// Vertices after welding by position.
    pub welded_vertices: usize,
    /// Median edge length of the welded rest mesh (fraction of the bounding-box diagonal):
    /// keep `settings.min_separation` below it.
    pub median_edge_length: f32,
    /// Triangles.
    pub triangles: usize,
    /// Joints of the skin.
    pub joints: usize,
    /// Intersecting face pairs of the rest mesh.
    pub rest_intersections: usize,
    /// One entry per evaluated frame.
    pub frames: Vec<FrameReport>,
}
