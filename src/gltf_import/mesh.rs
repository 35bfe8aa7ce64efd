//! The skinned primitives of one skin, concatenated into one triangle mesh with per-vertex
//! joint influences, remembering where each primitive's vertices went.

use glam::Vec3;

use crate::error::{Error, Result};

use super::io_error;

/// Where one glTF primitive's vertices and triangles sit in a [`SkinnedMesh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PrimitiveRange {
    /// The node instancing the mesh.
    pub node: usize,
    /// The glTF mesh.
    pub mesh: usize,
    /// The primitive within the mesh.
    pub primitive: usize,
    /// Index of the primitive's first vertex in the concatenated mesh.
    pub first_vertex: usize,
    /// Number of vertices (those of its POSITION accessor, in order).
    pub vertex_count: usize,
    /// Index of its first triangle in the concatenated mesh.
    pub first_triangle: usize,
    /// Number of triangles.
    pub triangle_count: usize,
}

/// Rest positions, triangles and joint influences of every skinned primitive of a skin.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinnedMesh {
    /// Bind-space positions of every vertex, primitive after primitive.
    pub positions: Vec<Vec3>,
    /// Three vertex indices (into `positions`) per triangle.
    pub triangles: Vec<u32>,
    /// The primitives, in order.
    pub primitives: Vec<PrimitiveRange>,
    /// Influences per vertex: 4 per JOINTS_n/WEIGHTS_n set.
    pub influences: usize,
    /// Skin joint index (into the skin's joint list) of each influence, `v * influences + k`.
    pub joints: Vec<u32>,
    /// Weight of each influence as stored (not renormalised).
    pub weights: Vec<f32>,
}

impl SkinnedMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len() / 3
    }

    /// Appends primitive `primitive` of mesh `mesh` instanced by `node`; joint indices are
    /// checked against `joint_count` and padded to [`SkinnedMesh::influences`] per vertex.
    pub(crate) fn push_primitive(
        &mut self,
        (node, mesh): (usize, usize),
        primitive: &gltf::Primitive<'_>,
        buffers: &[Vec<u8>],
        joint_count: usize,
    ) -> Result<()> {
        let context = |e: Error| {
            Error::new(
                e.kind,
                format!("mesh {mesh} primitive {}: {}", primitive.index(), e.message),
            )
        };
        let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| context(io_error("no POSITION attribute")))?
            .map(Vec3::from)
            .collect();
        let corners: Vec<u32> = match reader.read_indices() {
            Some(indices) => indices.into_u32().collect(),
            None => (0..positions.len() as u32).collect(),
        };
        let triangles = triangulate(primitive.mode(), &corners).map_err(context)?;
        if let Some(&bad) = triangles.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(context(io_error(format!(
                "index {bad} is out of range ({} vertices)",
                positions.len()
            ))));
        }
        let (joints, weights) =
            read_influences(&reader, positions.len(), self.influences, joint_count)
                .map_err(context)?;
        let first_vertex = self.positions.len();
        self.primitives.push(PrimitiveRange {
            node,
            mesh,
            primitive: primitive.index(),
            first_vertex,
            vertex_count: positions.len(),
            first_triangle: self.triangle_count(),
            triangle_count: triangles.len() / 3,
        });
        self.triangles
            .extend(triangles.iter().map(|&i| i + first_vertex as u32));
        self.positions.extend(positions);
        self.joints.extend(joints);
        self.weights.extend(weights);
        Ok(())
    }
}

/// Number of JOINTS_n/WEIGHTS_n sets a primitive has (consecutive from 0).
pub(crate) fn influence_sets(primitive: &gltf::Primitive<'_>) -> usize {
    let has = |name: String| {
        primitive
            .attributes()
            .any(|(semantic, _)| semantic.to_string() == name)
    };
    (0..).take_while(|n| has(format!("JOINTS_{n}"))).count()
}

/// Joint indices and weights of a primitive, `width` per vertex (missing sets padded with
/// zero weights), joint indices checked against `joint_count`.
fn read_influences<'a, 's, F>(
    reader: &gltf::mesh::Reader<'a, 's, F>,
    vertex_count: usize,
    width: usize,
    joint_count: usize,
) -> Result<(Vec<u32>, Vec<f32>)>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let mut joints = vec![0u32; vertex_count * width];
    let mut weights = vec![0f32; vertex_count * width];
    let mut set = 0;
    while let Some(read_joints) = reader.read_joints(set) {
        let read_weights = reader
            .read_weights(set)
            .ok_or_else(|| io_error(format!("JOINTS_{set} without WEIGHTS_{set}")))?;
        let base = 4 * set as usize;
        for (v, (j, w)) in read_joints
            .into_u16()
            .zip(read_weights.into_f32())
            .enumerate()
            .take(vertex_count)
        {
            for k in 0..4 {
                if usize::from(j[k]) >= joint_count {
                    return Err(Error::out_of_range(format!(
                        "vertex {v} uses joint {} but the skin has {joint_count} joints",
                        j[k]
                    )));
                }
                let slot = v * width + base + k;
                joints[slot] = u32::from(j[k]);
                weights[slot] = w[k];
            }
        }
        set += 1;
    }
    if set == 0 {
        return Err(io_error("no JOINTS_0/WEIGHTS_0 attributes (not skinned)"));
    }
    Ok((joints, weights))
}

/// Triangle corner list of a primitive's corners in `mode`; points and lines are refused.
fn triangulate(mode: gltf::mesh::Mode, corners: &[u32]) -> Result<Vec<u32>> {
    use gltf::mesh::Mode;
    match mode {
        Mode::Triangles => Ok(corners[..corners.len() / 3 * 3].to_vec()),
        Mode::TriangleStrip => Ok((2..corners.len())
            .flat_map(|i| {
                let (a, b, c) = (corners[i - 2], corners[i - 1], corners[i]);
                if i % 2 == 0 { [a, b, c] } else { [b, a, c] }
            })
            .collect()),
        Mode::TriangleFan => Ok((2..corners.len())
            .flat_map(|i| [corners[0], corners[i - 1], corners[i]])
            .collect()),
        other => Err(io_error(format!(
            "primitive mode {other:?} has no faces (only triangles, strips and fans are read)"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::triangulate;
    use gltf::mesh::Mode;

    #[test]
    fn strips_alternate_winding_and_fans_share_the_first_corner() {
        let corners = [0, 1, 2, 3, 4];
        assert_eq!(
            triangulate(Mode::TriangleStrip, &corners).unwrap(),
            vec![0, 1, 2, 2, 1, 3, 2, 3, 4]
        );
        assert_eq!(
            triangulate(Mode::TriangleFan, &corners).unwrap(),
            vec![0, 1, 2, 0, 2, 3, 0, 3, 4]
        );
        assert!(triangulate(Mode::Lines, &corners).is_err());
    }
}
