//! Evaluating frames: plain skinning, Delta Mush and the collision-resolved result side by
//! side, each counted for self-intersections on the welded mesh.

use std::time::Instant;

use deltamush::deformer::EvaluationReport;
use deltamush::gltf_import::Character;
use deltamush::intersections::find_self_intersections;
use deltamush::settings::Settings;
use deltamush::topology::{FaceList, Topology};
use deltamush::{Deformer, Result};
use glam::Vec3;

use crate::cli::DeformArgs;

/// Intersecting face pairs of one frame at each stage of the pipeline (serialised as the
/// report's `intersections` object: `skinning`, `delta_mush` and `result` are fixed names).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct StageCounts {
    /// Plain linear blend skinning.
    pub skinning: usize,
    /// Delta Mush without collision resolution.
    pub delta_mush: usize,
    /// The output (Delta Mush with collisions resolved, unless turned off).
    pub result: usize,
    /// Pairs of the output that are not already intersecting in the rest mesh.
    pub result_new: usize,
    /// Pairs of the Delta Mush that are not already intersecting in the rest mesh.
    pub delta_mush_new: usize,
    /// The smoothed skinned mesh (the "mush", where collision resolution starts).
    pub mush: usize,
    /// Output pairs in neither the rest mesh nor the mush: intersections that collision
    /// resolution's motion created (0 when it keeps its invariant).
    pub result_beyond_mush: usize,
}

/// One evaluated frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Animation time in seconds.
    pub time: f64,
    /// Output positions, one per input vertex, in bind space.
    pub positions: Vec<Vec3>,
    /// Intersection counts per stage.
    pub counts: StageCounts,
    /// The output deformer's report of this evaluation.
    pub report: EvaluationReport,
    /// Wall time of the output deformer's evaluation.
    pub milliseconds: f64,
}

/// The deformers of a bake: the output one (which also gives plain skinning) and, when
/// collisions are resolved, one for Delta Mush alone.
pub struct Stages {
    mush: Option<Deformer>,
    result: Deformer,
    rest_pairs: Vec<[u32; 2]>,
}

/// The settings of the output deformer for `args`.
pub fn output_settings(args: &DeformArgs) -> Settings {
    let mut settings = Settings::default();
    settings.smoothing.iterations = if args.no_mush { 0 } else { args.iterations };
    settings.collisions.enabled = !args.no_collisions;
    settings.collisions.min_separation = args.min_separation;
    settings
}

/// A bound deformer for `character` with `settings`.
fn bound_deformer(character: &Character, weld: f32, settings: &Settings) -> Result<Deformer> {
    let faces = FaceList {
        sizes: None,
        indices: &character.mesh.triangles,
    };
    let mut deformer = Deformer::new(&character.mesh.positions, faces, weld)?;
    deformer.set_skin(character.to_skin()?)?;
    deformer.bind(settings)?;
    Ok(deformer)
}

/// Positions of the welded vertices of `topology`, taken from per-input-vertex `positions`.
pub fn welded(topology: &Topology, positions: &[Vec3]) -> Vec<Vec3> {
    topology
        .representatives
        .iter()
        .map(|&r| positions[r as usize])
        .collect()
}

/// Intersecting face pairs of `positions` (one per input vertex) on the welded mesh.
pub fn intersecting_pairs(topology: &Topology, positions: &[Vec3]) -> Vec<[u32; 2]> {
    find_self_intersections(topology, &welded(topology, positions))
}

/// How many of the sorted pairs `pairs` are not in the sorted list `known`.
fn count_new(pairs: &[[u32; 2]], known: &[[u32; 2]]) -> usize {
    pairs
        .iter()
        .filter(|p| known.binary_search(p).is_err())
        .count()
}

impl Stages {
    /// Binds the deformers for `character` with `args`.
    pub fn new(character: &Character, args: &DeformArgs) -> Result<Self> {
        let output = output_settings(args);
        let mush = (!args.no_mush && !args.no_collisions)
            .then(|| {
                let mut settings = output.clone();
                settings.collisions.enabled = false;
                bound_deformer(character, args.weld, &settings)
            })
            .transpose()?;
        let result = bound_deformer(character, args.weld, &output)?;
        let rest_pairs = intersecting_pairs(result.topology(), &character.mesh.positions);
        Ok(Self {
            mush,
            result,
            rest_pairs,
        })
    }

    /// The welded topology (shared by every stage).
    pub fn topology(&self) -> &Topology {
        self.result.topology()
    }

    /// Face pairs already intersecting in the rest mesh.
    pub fn rest_pairs(&self) -> &[[u32; 2]] {
        &self.rest_pairs
    }

    /// Evaluates every stage at `time` for bone matrices `bones`.
    pub fn evaluate(&mut self, time: f64, bones: &[glam::Mat4]) -> Result<Frame> {
        let n = self.result.input_vertex_count();
        let mut skinned = vec![Vec3::ZERO; n];
        let method = self
            .result
            .settings()
            .map_or(Default::default(), |s| s.skinning);
        self.result.skin_only(method, bones, &mut skinned)?;
        let mut positions = vec![Vec3::ZERO; n];
        let start = Instant::now();
        self.result.evaluate(bones, &mut positions)?;
        let milliseconds = start.elapsed().as_secs_f64() * 1e3;
        let topology = self.result.topology();
        let smoothed: Vec<Vec3> = self
            .result
            .welded_mush()
            .iter()
            .map(|&p| p.into())
            .collect();
        let start_pairs = find_self_intersections(topology, &smoothed);
        let skinning = intersecting_pairs(topology, &skinned).len();
        let result_pairs = intersecting_pairs(topology, &positions);
        let mush_pairs = match &mut self.mush {
            Some(mush) => {
                let mut mushed = vec![Vec3::ZERO; n];
                mush.evaluate(bones, &mut mushed)?;
                Some(intersecting_pairs(topology, &mushed))
            }
            None => None,
        };
        let mush_pairs = mush_pairs.as_deref().unwrap_or(&result_pairs);
        Ok(Frame {
            time,
            counts: StageCounts {
                skinning,
                delta_mush: mush_pairs.len(),
                result: result_pairs.len(),
                result_new: count_new(&result_pairs, &self.rest_pairs),
                delta_mush_new: count_new(mush_pairs, &self.rest_pairs),
                mush: start_pairs.len(),
                result_beyond_mush: result_pairs
                    .iter()
                    .filter(|p| self.rest_pairs.binary_search(p).is_err())
                    .filter(|p| start_pairs.binary_search(p).is_err())
                    .count(),
            },
            positions,
            report: *self.result.report(),
            milliseconds,
        })
    }
}
