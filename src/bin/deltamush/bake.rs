//! `deltamush bake`: load, check, evaluate every frame, then write all outputs at once.

use std::path::{Path, PathBuf};
use std::time::Instant;

use deltamush::gltf_import::{Character, GltfSource};

use crate::CliResult;
use crate::cli::{BakeArgs, DeformArgs};
use crate::evaluate::{Frame, Stages};
use crate::output::Staging;
use crate::report::{FrameReport, Report, ReportSettings};
use crate::{glb, obj, progress, summary};

/// Where a bake writes.
#[derive(Clone, Debug, Default)]
pub struct Outputs {
    /// The GLB with the baked animation.
    pub glb: Option<PathBuf>,
    /// Directory for one OBJ per frame.
    pub obj_dir: Option<PathBuf>,
    /// The JSON report.
    pub report: Option<PathBuf>,
}

/// Everything a bake needs, from `bake` or `demo`.
pub struct Job {
    /// Name of the input in messages and the report.
    pub name: String,
    /// The input file's bytes.
    pub bytes: Vec<u8>,
    /// The input file's path (for .gltf side files), if it came from disk.
    pub path: Option<PathBuf>,
    /// Skin index.
    pub skin: usize,
    /// Animation name or index; `None` = the first, if any.
    pub animation: Option<String>,
    /// Sampling rate.
    pub fps: f64,
    /// Explicit times instead of every frame.
    pub poses: Vec<f64>,
    /// Deformer settings.
    pub deform: DeformArgs,
    /// Output paths.
    pub outputs: Outputs,
}

/// Runs `deltamush bake`.
pub fn run(args: &BakeArgs) -> CliResult<()> {
    let bytes = std::fs::read(&args.input)
        .map_err(|e| format!("cannot read {}: {e}", args.input.display()))?;
    run_job(Job {
        name: args.input.display().to_string(),
        bytes,
        path: Some(args.input.clone()),
        skin: args.skin,
        animation: args.animation.clone(),
        fps: args.fps,
        poses: args.pose.clone(),
        deform: args.deform.clone(),
        outputs: Outputs {
            glb: Some(args.out.clone()),
            obj_dir: args.obj_dir.clone(),
            report: args.report.clone(),
        },
    })
}

/// Parses and loads the input of `job`.
pub fn load(job: &Job) -> CliResult<(GltfSource, Character)> {
    let base_dir = job.path.as_deref().and_then(Path::parent);
    let mut source = GltfSource::from_slice(&job.bytes, base_dir)
        .map_err(|e| format!("{}: {}", job.name, e.message))?;
    source.path = job.path.clone();
    let character = if job.skin == 0 {
        Character::load_first(&source)
    } else {
        Character::load(&source, job.skin)
    }
    .map_err(|e| format!("{}: {}", job.name, e.message))?;
    Ok((source, character))
}

/// The animation to sample: the named one, else the first, else none (rest pose).
fn choose_animation(job: &Job, character: &Character) -> CliResult<Option<usize>> {
    match &job.animation {
        Some(key) => character
            .find_animation(key)
            .map(Some)
            .map_err(|e| e.message),
        None => Ok((!character.animations.is_empty()).then_some(0)),
    }
}

/// The times to evaluate: the `--pose` times (sorted, distinct), or every frame of the
/// animation at `fps`, or the rest pose; at most `max_frames` of them.
fn frame_times(job: &Job, character: &Character, animation: Option<usize>) -> CliResult<Vec<f64>> {
    if !(job.fps.is_finite() && job.fps > 0.0) {
        return Err(format!("--fps must be a positive number, not {}", job.fps));
    }
    let mut times = if !job.poses.is_empty() {
        if let Some(t) = job.poses.iter().find(|t| !t.is_finite()) {
            return Err(format!("--pose time {t} is not a finite number"));
        }
        let mut poses = job.poses.clone();
        poses.sort_by(f64::total_cmp);
        poses.dedup();
        poses
    } else {
        match animation {
            Some(a) => character.animations[a].frame_times(job.fps),
            None => vec![0.0],
        }
    };
    if let Some(max) = job.deform.max_frames {
        if max == 0 {
            return Err("--max-frames must be at least 1".into());
        }
        times.truncate(max);
    }
    Ok(times)
}

/// The label of an animation in messages and the report.
fn animation_label(character: &Character, animation: Option<usize>) -> Option<String> {
    animation.map(|a| match &character.animations[a].name {
        Some(name) => name.clone(),
        None => format!("#{a}"),
    })
}

/// Loads, bakes and writes one job; prints the summary.
pub fn run_job(job: Job) -> CliResult<()> {
    let started = Instant::now();
    let (source, character) = load(&job)?;
    let animation = choose_animation(&job, &character)?;
    let times = frame_times(&job, &character, animation)?;
    let json = glb::input_json(&job.bytes)?;
    if job.outputs.glb.is_some() {
        glb::check_writable(&json, &character)?;
    }
    let mut stages =
        Stages::new(&character, &job.deform).map_err(|e| format!("{}: {}", job.name, e.message))?;
    let label = animation_label(&character, animation);
    print_header(&job, &character, &stages, label.as_deref(), times.len());
    let median_edge = stages.topology().median_edge_length();
    if let Some(warning) = separation_warning(&job.deform, median_edge) {
        eprintln!("warning: {warning}");
    }
    let frames = evaluate_frames(&mut stages, &character, animation, &times)?;
    let rest = stages.rest_pairs().len();
    let report = Report {
        input: job.name.clone(),
        animation: label.clone(),
        settings: ReportSettings {
            iterations: crate::evaluate::output_settings(&job.deform)
                .smoothing
                .iterations,
            collisions: !job.deform.no_collisions,
            min_separation: job.deform.min_separation,
            weld_tolerance: job.deform.weld,
            fps: job.poses.is_empty().then_some(job.fps),
        },
        vertices: character.mesh.positions.len(),
        welded_vertices: stages.topology().vertex_count(),
        median_edge_length: median_edge,
        triangles: character.mesh.triangle_count(),
        joints: character.joints.len(),
        rest_intersections: rest,
        frames: frames.iter().map(FrameReport::from).collect(),
    };
    let bake = glb::Bake {
        source: &source,
        json,
        character: &character,
        animation,
        frames: &frames,
        name: format!("{} (deltamush)", label.as_deref().unwrap_or("rest pose")),
    };
    let written = write_outputs(&job.outputs, bake, &report)?;
    println!("{}", summary::table(&frames, rest));
    for line in written {
        println!("  wrote {line}");
    }
    println!("  done in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// Prints what is about to be baked.
fn print_header(
    job: &Job,
    character: &Character,
    stages: &Stages,
    label: Option<&str>,
    frames: usize,
) {
    let what = match label {
        Some(name) => format!("animation {name:?}"),
        None => "the rest pose (no animation)".to_owned(),
    };
    println!("deltamush: {} - {what}, {frames} frames", job.name);
    println!(
        "  {} vertices ({} welded), {} triangles in {} primitives, {} joints",
        character.mesh.positions.len(),
        stages.topology().vertex_count(),
        character.mesh.triangle_count(),
        character.mesh.primitives.len(),
        character.joints.len()
    );
}

/// Why `args`' minimum separation will be slow on a mesh of median edge length `median`
/// (`Topology::median_edge_length`), if it is above it (a mesh without edges, median 0, has
/// nothing to collide).
fn separation_warning(args: &DeformArgs, median: f32) -> Option<String> {
    let slow = median > 0.0 && args.min_separation > median;
    (!args.no_collisions && slow).then(|| {
        format!(
            "--min-separation {} is above the mesh's median edge length ({median:.2e} of the \
             diagonal): nearly every face becomes a collision candidate of faces a few rings \
             away, and a frame may take seconds to minutes; keep it below the edge lengths",
            args.min_separation
        )
    })
}

/// Evaluates every time, with a progress bar.
fn evaluate_frames(
    stages: &mut Stages,
    character: &Character,
    animation: Option<usize>,
    times: &[f64],
) -> CliResult<Vec<Frame>> {
    let bar = progress::frames_bar(times.len());
    let mut frames = Vec::with_capacity(times.len());
    for &time in times {
        let bones = character.bone_matrices_at(animation, time);
        let frame = stages
            .evaluate(time, &bones)
            .map_err(|e| format!("frame at t={time}: {}", e.message))?;
        frames.push(frame);
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(frames)
}

/// Writes every requested output (staged, renamed at the end); returns what was written.
fn write_outputs(
    outputs: &Outputs,
    bake: glb::Bake<'_>,
    report: &Report,
) -> CliResult<Vec<String>> {
    let mut staging = Staging::default();
    let mut written = Vec::new();
    if let Some(dir) = &outputs.obj_dir {
        for (k, frame) in bake.frames.iter().enumerate() {
            let comment = format!("deltamush frame {k} at t={} s (bind space)", frame.time);
            let text = obj::obj_text(bake.character, &frame.positions, &comment);
            staging.write(&dir.join(obj::frame_file_name(k)), text.as_bytes())?;
        }
        written.push(format!(
            "{} OBJ files into {}",
            bake.frames.len(),
            dir.display()
        ));
    }
    if let Some(path) = &outputs.report {
        let text = serde_json::to_string_pretty(report).map_err(|e| e.to_string())?;
        staging.write(path, text.as_bytes())?;
        written.push(format!("report {}", path.display()));
    }
    if let Some(path) = &outputs.glb {
        let frames = bake.frames.len();
        let bytes = glb::write_glb(bake)?;
        staging.write(path, &bytes)?;
        written.push(format!(
            "{} ({frames} morph targets, animation \"{}\")",
            path.display(),
            report.animation.as_deref().unwrap_or("rest pose")
        ));
    }
    staging.commit()?;
    Ok(written)
}
