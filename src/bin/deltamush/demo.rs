//! `deltamush demo`: the bake on the bundled MakeHuman character (CC0, see assets/README.md).

use crate::CliResult;
use crate::bake::{Job, Outputs, run_job};
use crate::cli::DemoArgs;

/// The bundled character, compiled in so the demo runs from anywhere.
const CHARACTER: &[u8] = include_bytes!("../../../assets/MakeHuman_female_game_engine.glb");

/// Runs `deltamush demo`.
pub fn run(args: &DemoArgs) -> CliResult<()> {
    let dir = &args.out_dir;
    run_job(Job {
        name: "assets/MakeHuman_female_game_engine.glb (bundled)".to_owned(),
        bytes: CHARACTER.to_vec(),
        path: None,
        skin: 0,
        animation: None,
        fps: args.fps,
        poses: Vec::new(),
        deform: args.deform.clone(),
        outputs: Outputs {
            glb: Some(dir.join("MakeHuman_deltamush.glb")),
            obj_dir: Some(dir.join("obj")),
            report: Some(dir.join("report.json")),
        },
    })?;
    println!(
        "  play it: open {} in Blender or https://threejs.org/editor and run the animation \"stress_poses (deltamush)\"",
        dir.join("MakeHuman_deltamush.glb").display()
    );
    Ok(())
}
