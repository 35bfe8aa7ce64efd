//! Wavefront OBJ of one frame: every input vertex in input order, then the triangles, one
//! group per glTF primitive.

use std::fmt::Write;

use deltamush::gltf_import::Character;
use glam::Vec3;

/// The OBJ text of `positions` (one per input vertex of `character`, bind space).
pub fn obj_text(character: &Character, positions: &[Vec3], comment: &str) -> String {
    let mut text = String::with_capacity(positions.len() * 40);
    let _ = writeln!(text, "# {comment}");
    for p in positions {
        // `{}` prints the shortest decimal that reads back to the same f32.
        let _ = writeln!(text, "v {} {} {}", p.x, p.y, p.z);
    }
    for range in &character.mesh.primitives {
        let _ = writeln!(
            text,
            "g node{}_mesh{}_primitive{}",
            range.node, range.mesh, range.primitive
        );
        let triangles = &character.mesh.triangles
            [3 * range.first_triangle..3 * (range.first_triangle + range.triangle_count)];
        for t in triangles.chunks_exact(3) {
            let _ = writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
    }
    text
}

/// File name of frame `index` in an OBJ directory.
pub fn frame_file_name(index: usize) -> String {
    format!("frame_{index:04}.obj")
}
