//! The node hierarchy of a glTF scene: parents, rest transforms, world matrices of a pose.

use glam::{DMat4, DQuat, DVec3, Mat4};

use crate::error::Result;

use super::io_error;

/// A node's transform relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LocalTransform {
    /// A matrix as stored in the file (such nodes are never animated, per the glTF spec).
    Matrix(DMat4),
    /// Translation, rotation (unit quaternion) and scale: `T * R * S`.
    Trs {
        /// Translation.
        translation: DVec3,
        /// Rotation.
        rotation: DQuat,
        /// Scale along the node's axes.
        scale: DVec3,
    },
}

impl LocalTransform {
    /// The matrix of this transform.
    pub fn matrix(&self) -> DMat4 {
        match *self {
            Self::Matrix(m) => m,
            Self::Trs {
                translation,
                rotation,
                scale,
            } => DMat4::from_scale_rotation_translation(scale, rotation, translation),
        }
    }

    /// This transform as translation, rotation and scale (a matrix is decomposed).
    pub fn to_trs(self) -> (DVec3, DQuat, DVec3) {
        match self {
            Self::Matrix(m) => {
                let (scale, rotation, translation) = m.to_scale_rotation_translation();
                (translation, rotation, scale)
            }
            Self::Trs {
                translation,
                rotation,
                scale,
            } => (translation, rotation, scale),
        }
    }
}

/// Every node of a document, with its parent and rest transform.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeTree {
    /// Parent of each node, `None` for a root.
    pub parents: Vec<Option<usize>>,
    /// Rest (unanimated) transform of each node.
    pub rest: Vec<LocalTransform>,
    /// Name of each node, if it has one.
    pub names: Vec<Option<String>>,
    /// Node indices ordered so that every parent comes before its children.
    order: Vec<usize>,
}

impl NodeTree {
    /// Reads the hierarchy; fails if a node has two parents or the hierarchy has a cycle.
    pub fn from_document(document: &gltf::Document) -> Result<Self> {
        let count = document.nodes().len();
        let mut parents = vec![None; count];
        for node in document.nodes() {
            for child in node.children() {
                if parents[child.index()].replace(node.index()).is_some() {
                    return Err(io_error(format!(
                        "node {} has more than one parent",
                        child.index()
                    )));
                }
            }
        }
        let rest = document.nodes().map(|n| rest_transform(&n)).collect();
        let names = document
            .nodes()
            .map(|n| n.name().map(str::to_owned))
            .collect();
        let children: Vec<Vec<usize>> = document
            .nodes()
            .map(|n| n.children().map(|c| c.index()).collect())
            .collect();
        let order = parent_first_order(&children, &parents)?;
        Ok(Self {
            parents,
            rest,
            names,
            order,
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.parents.len()
    }

    /// Whether the document has no nodes.
    pub fn is_empty(&self) -> bool {
        self.parents.is_empty()
    }

    /// The rest pose: every node at its stored transform.
    pub fn rest_pose(&self) -> Vec<LocalTransform> {
        self.rest.clone()
    }

    /// World matrix of every node for `pose` (one local transform per node).
    pub fn world_matrices(&self, pose: &[LocalTransform]) -> Vec<DMat4> {
        let mut world = vec![DMat4::IDENTITY; self.len()];
        for &node in &self.order {
            let local = pose[node].matrix();
            world[node] = match self.parents[node] {
                Some(parent) => world[parent] * local,
                None => local,
            };
        }
        world
    }

    /// The chain from `node` up to its root, `node` first.
    pub fn ancestors(&self, node: usize) -> Vec<usize> {
        std::iter::successors(Some(node), |&n| self.parents[n]).collect()
    }
}

/// A node's stored transform, as a matrix or as translation/rotation/scale.
fn rest_transform(node: &gltf::Node<'_>) -> LocalTransform {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            LocalTransform::Matrix(Mat4::from_cols_array_2d(&matrix).as_dmat4())
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => LocalTransform::Trs {
            translation: DVec3::from(translation.map(f64::from)),
            rotation: DQuat::from_array(rotation.map(f64::from)).normalize(),
            scale: DVec3::from(scale.map(f64::from)),
        },
    }
}

/// Nodes in an order where parents precede children; fails on a cycle.
fn parent_first_order(children: &[Vec<usize>], parents: &[Option<usize>]) -> Result<Vec<usize>> {
    let mut order: Vec<usize> = (0..parents.len())
        .filter(|&n| parents[n].is_none())
        .collect();
    let mut next = 0;
    while next < order.len() {
        order.extend_from_slice(&children[order[next]]);
        next += 1;
    }
    if order.len() != parents.len() {
        return Err(io_error("the node hierarchy has a cycle"));
    }
    Ok(order)
}
