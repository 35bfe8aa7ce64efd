//! Shared by tests/sweep_characters.rs and benches/sweep.rs: a character from
//! `shared/data/assets` bound twice (plain Delta Mush, and with collision resolution), with
//! the sample times of the data set's manifest, and the figures of one frame.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use deltamush::Deformer;
use deltamush::gltf_import::{Character, GltfSource};
use deltamush::intersections::find_self_intersections;
use deltamush::settings::{Settings, SkinningMethod};
use deltamush::topology::{FaceList, Topology};
use glam::{Mat4, Vec3};

/// Weld tolerance (fraction of the bbox diagonal) the data set's counts were made with.
pub const WELD_TOLERANCE: f32 = 1e-6;

/// The shared assets folder.
pub fn assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/assets")
}

/// A character with a plain Delta Mush deformer and one that resolves collisions.
pub struct Rig {
    /// The imported character.
    pub character: Character,
    /// Delta Mush, collisions off.
    pub plain: Deformer,
    /// Delta Mush with collision resolution.
    pub ours: Deformer,
    /// Face pairs intersecting in the rest mesh.
    pub rest_pairs: Vec<[u32; 2]>,
    /// Rest bounding-box diagonal.
    pub diagonal: f32,
    out: Vec<Vec3>,
}

/// Loads `file` and binds both deformers with `settings` (collisions forced off / on).
pub fn rig(file: &str, settings: &Settings) -> Rig {
    let source = GltfSource::open(&assets_dir().join(file)).expect("asset opens");
    let character = Character::load_first(&source).expect("a skinned character");
    let make = |collisions: bool| {
        let mesh = &character.mesh;
        let faces = FaceList {
            sizes: None,
            indices: &mesh.triangles,
        };
        let mut d = Deformer::new(&mesh.positions, faces, WELD_TOLERANCE).expect("mesh");
        d.set_skin(character.to_skin().expect("skin"))
            .expect("skin set");
        let mut s = settings.clone();
        s.collisions.enabled = collisions;
        d.bind(&s).expect("bind");
        d
    };
    let (plain, ours) = (make(false), make(true));
    let topology = ours.topology();
    let rest_pairs = find_self_intersections(topology, &topology.positions);
    let diagonal = character.rest_diagonal();
    let out = vec![Vec3::ZERO; character.mesh.positions.len()];
    Rig {
        character,
        plain,
        ours,
        rest_pairs,
        diagonal,
        out,
    }
}

/// Every sample time of every animation listed in the manifest for `file`:
/// `(animation index, animation name, time)`.
pub fn manifest_samples(file: &str, character: &Character) -> Vec<(usize, String, f64)> {
    let text = std::fs::read_to_string(assets_dir().join("manifest.json")).expect("manifest");
    let manifest: serde_json::Value = serde_json::from_str(&text).expect("manifest json");
    let entry = manifest["assets"]
        .as_array()
        .expect("assets")
        .iter()
        .find(|e| e["file"] == file)
        .expect("asset in manifest");
    let mut samples = Vec::new();
    for (index, listed) in entry["lbs_self_intersections"]
        .as_array()
        .expect("lbs counts")
        .iter()
        .enumerate()
    {
        let name = listed["animation"].as_str().unwrap_or("").to_owned();
        let animation = character
            .animations
            .iter()
            .position(|a| a.name.as_deref() == Some(name.as_str()))
            .unwrap_or(index);
        for sample in listed["samples"].as_array().expect("samples") {
            let at = sample["at"].as_str().unwrap_or("");
            if let Some(t) = at.strip_prefix("t=").and_then(|t| t.parse::<f64>().ok()) {
                samples.push((animation, name.clone(), t));
            }
        }
    }
    samples
}

/// The manifest's plain-skinning count at `time` of `animation_name` (face pairs of welded
/// triangles, by a segment-triangle test).
pub fn manifest_lbs_pairs(file: &str, animation_name: &str, time: f64) -> Option<u64> {
    let text = std::fs::read_to_string(assets_dir().join("manifest.json")).ok()?;
    let manifest: serde_json::Value = serde_json::from_str(&text).ok()?;
    let entry = manifest["assets"]
        .as_array()?
        .iter()
        .find(|e| e["file"] == file)?;
    let listed = entry["lbs_self_intersections"]
        .as_array()?
        .iter()
        .find(|l| l["animation"].as_str() == Some(animation_name))?;
    listed["samples"].as_array()?.iter().find_map(|s| {
        let t: f64 = s["at"].as_str()?.strip_prefix("t=")?.parse().ok()?;
        ((t - time).abs() < 1e-9).then(|| s["pairs"].as_u64())?
    })
}

/// Figures of one frame.
#[derive(Clone, Debug, Default)]
pub struct FrameFigures {
    /// Intersecting face pairs of plain linear blend skinning.
    pub skinning: usize,
    /// Of plain Delta Mush.
    pub delta_mush: usize,
    /// Of the mush (the smoothed skinned mesh, the sweep's start).
    pub mush: usize,
    /// Of the mush, not present in the rest mesh.
    pub mush_new: usize,
    /// Of ours.
    pub ours: usize,
    /// Of ours, not present in the rest mesh.
    pub ours_new: usize,
    /// Of ours, present in neither the rest mesh nor the mush.
    pub ours_beyond: usize,
    /// Events of the sweep (all passes).
    pub events: u64,
    /// Vertices frozen.
    pub frozen: u64,
    /// Pairs in contact in the mush.
    pub mush_contacts: u64,
    /// Excluded pairs (rest overlaps).
    pub excluded: u64,
    /// Milliseconds of the whole evaluation with collisions.
    pub evaluate_ms: f64,
    /// Of which collision resolution.
    pub collision_ms: f64,
    /// Largest distance of ours from plain Delta Mush, relative to the bbox diagonal.
    pub max_distance: f32,
    /// Mean distance of ours from plain Delta Mush, relative to the bbox diagonal.
    pub mean_distance: f32,
    /// Smallest delta scale.
    pub min_scale: f32,
}

/// Welded positions from per-input-vertex positions (each welded vertex's representative).
pub fn welded(topology: &Topology, per_input: &[Vec3]) -> Vec<Vec3> {
    topology
        .representatives
        .iter()
        .map(|&r| per_input[r as usize])
        .collect()
}

/// Number of pairs of `pairs` not in the (sorted) `rest`.
fn new_pairs(pairs: &[[u32; 2]], rest: &[[u32; 2]]) -> usize {
    pairs
        .iter()
        .filter(|p| rest.binary_search(p).is_err())
        .count()
}

/// The plain deformer's state after one evaluation, in double precision (welded ids).
pub struct PlainPose {
    /// The bound topology.
    pub topology: Topology,
    /// The mush.
    pub mush: Vec<glam::DVec3>,
    /// The full Delta Mush result.
    pub full: Vec<glam::DVec3>,
}

impl Rig {
    /// Evaluates plain Delta Mush at `time` of `animation` and returns its mush and result.
    pub fn plain_pose(&mut self, animation: usize, time: f64) -> PlainPose {
        let bones = self.bones(animation, time);
        let mut out = vec![Vec3::ZERO; self.character.mesh.positions.len()];
        self.plain.evaluate(&bones, &mut out).expect("evaluate");
        PlainPose {
            topology: self.plain.topology().clone(),
            mush: self
                .plain
                .welded_mush()
                .iter()
                .map(|p| p.as_dvec3())
                .collect(),
            full: self
                .plain
                .welded_positions()
                .iter()
                .map(|p| p.as_dvec3())
                .collect(),
        }
    }

    /// Bone matrices at `time` of `animation`.
    pub fn bones(&self, animation: usize, time: f64) -> Vec<Mat4> {
        self.character.bone_matrices_at(Some(animation), time)
    }

    /// Evaluates ours at a pose (for timing), returning the evaluation's milliseconds.
    pub fn evaluate_ours(&mut self, bones: &[Mat4]) -> f64 {
        let clock = std::time::Instant::now();
        self.ours.evaluate(bones, &mut self.out).expect("evaluate");
        clock.elapsed().as_secs_f64() * 1e3
    }

    /// Every figure of one frame.
    pub fn frame(&mut self, animation: usize, time: f64) -> FrameFigures {
        let bones = self.bones(animation, time);
        let topology = self.ours.topology().clone();
        let count = |p: &[Vec3]| find_self_intersections(&topology, p);
        let mut figures = FrameFigures::default();

        self.plain
            .skin_only(SkinningMethod::LinearBlend, &bones, &mut self.out)
            .expect("skin");
        figures.skinning = count(&welded(&topology, &self.out)).len();

        self.plain
            .evaluate(&bones, &mut self.out)
            .expect("evaluate");
        let plain = self.plain.welded_positions().to_vec();
        figures.delta_mush = count(&plain).len();
        let mush_points: Vec<glam::Vec3> =
            self.plain.welded_mush().iter().map(|&p| p.into()).collect();
        let mush = count(&mush_points);
        figures.mush = mush.len();
        figures.mush_new = new_pairs(&mush, &self.rest_pairs);

        figures.evaluate_ms = self.evaluate_ours(&bones);
        let ours = self.ours.welded_positions().to_vec();
        let ours_pairs = count(&ours);
        figures.ours = ours_pairs.len();
        figures.ours_new = new_pairs(&ours_pairs, &self.rest_pairs);
        figures.ours_beyond = ours_pairs
            .iter()
            .filter(|p| self.rest_pairs.binary_search(p).is_err() && mush.binary_search(p).is_err())
            .count();
        let report = *self.ours.report();
        figures.events = report.event_count;
        figures.frozen = report.frozen_vertex_count;
        figures.mush_contacts = report.mush_contact_count;
        figures.excluded = report.excluded_pair_count;
        figures.collision_ms = report.collision_ms;
        figures.min_scale = report.min_delta_scale;
        let distances: Vec<f32> = ours
            .iter()
            .zip(&plain)
            .map(|(a, b)| (*a - *b).length() / self.diagonal)
            .collect();
        figures.max_distance = distances.iter().copied().fold(0.0, f32::max);
        figures.mean_distance = distances.iter().sum::<f32>() / distances.len().max(1) as f32;
        figures
    }

    /// Largest and mean change of the delta scales between consecutive frames at `fps`
    /// over `[from, to]` of `animation`.
    pub fn scale_flicker(&mut self, animation: usize, from: f64, to: f64, fps: f64) -> (f32, f32) {
        let mut previous: Option<Vec<f32>> = None;
        let (mut max, mut sum, mut count) = (0f32, 0f64, 0usize);
        let steps = ((to - from) * fps).round() as usize;
        for k in 0..=steps {
            let bones = self.bones(animation, from + k as f64 / fps);
            self.ours.evaluate(&bones, &mut self.out).expect("evaluate");
            let scales = self.ours.delta_scales().to_vec();
            if let Some(prev) = &previous {
                for (a, b) in scales.iter().zip(prev) {
                    let change = (a - b).abs();
                    max = max.max(change);
                    sum += change as f64;
                    count += 1;
                }
            }
            previous = Some(scales);
        }
        (max, (sum / count.max(1) as f64) as f32)
    }
}
