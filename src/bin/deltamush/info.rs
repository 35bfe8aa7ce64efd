//! `deltamush info`: what a glTF file holds, and the topology the deformer would see.

use deltamush::gltf_import::{Character, GltfSource};
use deltamush::topology::{FaceList, Topology};

use crate::CliResult;
use crate::cli::InfoArgs;
use crate::evaluate::intersecting_pairs;

/// Runs `deltamush info`.
pub fn run(args: &InfoArgs) -> CliResult<()> {
    let source = GltfSource::open(&args.input).map_err(|e| e.message)?;
    println!("{}", args.input.display());
    print_meshes(&source);
    print_animations(&source);
    if source.document.skins().len() == 0 {
        println!("skins: none (nothing for the deformer to do)");
    }
    for skin in 0..source.document.skins().len() {
        let character = Character::load(&source, skin)
            .map_err(|e| format!("{}: {}", args.input.display(), e.message))?;
        print_skin(&character, args.weld)?;
    }
    Ok(())
}

/// One line per mesh: primitives, vertices, and whether a skinned node uses it.
fn print_meshes(source: &GltfSource) {
    println!("meshes: {}", source.document.meshes().len());
    for mesh in source.document.meshes() {
        let vertices: usize = mesh
            .primitives()
            .filter_map(|p| p.get(&gltf::Semantic::Positions).map(|a| a.count()))
            .sum();
        let skinned = source
            .document
            .nodes()
            .any(|n| n.skin().is_some() && n.mesh().is_some_and(|m| m.index() == mesh.index()));
        println!(
            "  {}: {:?}, {} primitives, {vertices} vertices{}",
            mesh.index(),
            mesh.name().unwrap_or("(unnamed)"),
            mesh.primitives().len(),
            if skinned { ", skinned" } else { "" }
        );
    }
}

/// One line per animation: name, time range, channels, most keys.
fn print_animations(source: &GltfSource) {
    let Ok(animations) = Character::load_first(source).map(|c| c.animations) else {
        println!("animations: {}", source.document.animations().len());
        return;
    };
    println!("animations: {}", animations.len());
    for (i, a) in animations.iter().enumerate() {
        println!(
            "  {i}: {:?}, {:.3} s to {:.3} s, {} channels, up to {} keys",
            a.name.as_deref().unwrap_or("(unnamed)"),
            a.start,
            a.end,
            a.channels.len(),
            a.max_keyframes()
        );
    }
}

/// The skin's joints and the welded topology of its mesh, with rest-pose intersections.
fn print_skin(character: &Character, weld: f32) -> CliResult<()> {
    let mesh = &character.mesh;
    println!(
        "skin {}: {:?}, {} joints, {} primitives, {} vertices, {} triangles, {} influences per vertex",
        character.skin,
        character.name.as_deref().unwrap_or("(unnamed)"),
        character.joints.len(),
        mesh.primitives.len(),
        mesh.positions.len(),
        mesh.triangle_count(),
        mesh.influences
    );
    let faces = FaceList {
        sizes: None,
        indices: &mesh.triangles,
    };
    let topology = Topology::build(&mesh.positions, faces, weld).map_err(|e| e.message)?;
    let s = topology.summary();
    println!(
        "  topology (welded at {weld} of the diagonal): {} vertices, {} edges, {} faces",
        s.vertex_count, s.edge_count, s.face_count
    );
    println!(
        "  boundary: {} edges in {} loops; non-manifold: {} edges, {} vertices; isolated vertices: {}; degenerate faces: {}",
        s.boundary_edge_count,
        s.boundary_loop_count,
        s.nonmanifold_edge_count,
        s.nonmanifold_vertex_count,
        s.isolated_vertex_count,
        s.degenerate_face_count
    );
    println!(
        "  median edge: {:.2e} of the diagonal (keep --min-separation below it)",
        topology.median_edge_length()
    );
    let pairs = intersecting_pairs(&topology, &mesh.positions);
    println!("  rest pose: {} intersecting face pairs", pairs.len());
    Ok(())
}
