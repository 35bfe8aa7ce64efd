//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use deltamush::settings::CollisionSettings;

/// Delta Mush for skinned glTF characters, with self-intersections resolved by continuous
/// collision detection.
#[derive(Parser, Debug)]
#[command(name = "deltamush", version)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Evaluate every frame of an animation and write the corrected animation.
    Bake(BakeArgs),
    /// Bake the bundled MakeHuman character into ./out/ (the first thing to run).
    Demo(DemoArgs),
    /// Describe a glTF file: meshes, skins, joints, animations, topology, rest intersections.
    Info(InfoArgs),
}

/// Deformer settings shared by `bake` and `demo`.
#[derive(Args, Debug, Clone)]
pub struct DeformArgs {
    /// Smoothing iterations of Delta Mush.
    #[arg(long, default_value_t = 10)]
    pub iterations: u32,
    /// Plain skinning only (no smoothing, no deltas).
    #[arg(long)]
    pub no_mush: bool,
    /// Delta Mush without self-intersection resolution.
    #[arg(long)]
    pub no_collisions: bool,
    /// Gap kept between colliding elements, as a fraction of the rest bounding-box diagonal
    /// (the CCD tolerance follows it).
    #[arg(
        long,
        default_value_t = CollisionSettings::default().min_separation,
        allow_negative_numbers = true,
        value_parser = non_negative_fraction
    )]
    pub min_separation: f32,
    /// Weld tolerance, as a fraction of the bounding-box diagonal (negative: no welding).
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true)]
    pub weld: f32,
    /// Evaluate at most this many frames (the first ones), e.g. for quick checks.
    #[arg(long)]
    pub max_frames: Option<usize>,
}

/// `deltamush bake`.
#[derive(Args, Debug, Clone)]
pub struct BakeArgs {
    /// The skinned character (.glb or .gltf).
    pub input: PathBuf,
    /// Output .glb: the input plus the corrected animation as morph targets.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write one OBJ per frame (frame_0000.obj, ...) into this directory.
    #[arg(long)]
    pub obj_dir: Option<PathBuf>,
    /// Write a JSON report (per frame intersections, events, timings) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Animation to bake, by name or index (default: the first one).
    #[arg(long)]
    pub animation: Option<String>,
    /// Frames per second at which the animation is sampled.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Evaluate only these times in seconds (comma separated) instead of every frame; works
    /// without any animation too (the rest pose).
    #[arg(long, value_delimiter = ',')]
    pub pose: Vec<f64>,
    /// Skin to bake when the file has several.
    #[arg(long, default_value_t = 0)]
    pub skin: usize,
    /// Deformer settings.
    #[command(flatten)]
    pub deform: DeformArgs,
}

/// `deltamush demo`.
#[derive(Args, Debug, Clone)]
pub struct DemoArgs {
    /// Where to write the results.
    #[arg(long, default_value = "out")]
    pub out_dir: PathBuf,
    /// Frames per second. The bundled animation has one key per second (a pose on every odd
    /// second, the rest pose on every even one), so 1 fps bakes every key.
    #[arg(long, default_value_t = 1.0)]
    pub fps: f64,
    /// Deformer settings.
    #[command(flatten)]
    pub deform: DeformArgs,
}

/// `deltamush info`.
#[derive(Args, Debug, Clone)]
pub struct InfoArgs {
    /// The glTF file (.glb or .gltf).
    pub input: PathBuf,
    /// Weld tolerance, as a fraction of the bounding-box diagonal (negative: no welding).
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true)]
    pub weld: f32,
}

/// Parses a fraction of the bounding-box diagonal that must be finite and at least 0.
fn non_negative_fraction(text: &str) -> Result<f32, String> {
    let value: f32 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(format!("must be a finite number >= 0, not {text}"))
    }
}
