//! Per pair of leaves of a fixed triangle layout, which of their triangle pairs belong to
//! faces sharing a welded vertex (the pairs the check always skips). Made once from the
//! topology and the leaf order, so the traversal drops those pairs with one mask instead of
//! deciding each: on a character most box-overlap candidates are such neighbours.

use rayon::prelude::*;

use crate::ccd::box_tree::WIDTH;
use crate::csr::csr;
use crate::topology::Topology;

/// Leaves per parallel task when the masks are made.
const LEAVES_PER_TASK: usize = 256;

/// For each leaf `a`, the leaves `b ≥ a` holding a triangle of a face that shares a welded
/// vertex with the face of one of `a`'s triangles, each with the mask of those triangle pairs
/// (bit `4i + j`: triangle `i` of `a`, `j` of `b`). (A second table one level up, of the
/// pairs of leaves whose every triangle pair is related, so that their boxes are not even
/// tested, measured slower on MakeHuman: such leaf pairs are few and the lookup costs.)
#[derive(Clone, Debug, Default)]
pub(crate) struct NeighbourMasks {
    /// Per leaf, the neighbouring leaves and the related triangle pairs with each.
    leaves: Table,
}

/// Per node `a` of a level, some nodes `b ≥ a` of the same level, each with a mask of child
/// pairs (bit `4i + j`), stored as a sparse matrix by rows.
#[derive(Clone, Debug, Default)]
struct Table {
    /// Row `a` is `columns[offsets[a]..offsets[a + 1]]`, in increasing order.
    offsets: Vec<u32>,
    /// The nodes `b`.
    columns: Vec<u32>,
    /// The mask of each.
    masks: Vec<u16>,
}

impl Table {
    /// The table of `rows`, each sorted by node.
    fn of_rows(rows: Vec<Vec<(u32, u16)>>) -> Self {
        let mut offsets = Vec::with_capacity(rows.len() + 1);
        offsets.push(0);
        let mut total = 0;
        for row in &rows {
            total += row.len() as u32;
            offsets.push(total);
        }
        let (columns, masks) = rows.into_iter().flatten().unzip();
        Self {
            offsets,
            columns,
            masks,
        }
    }

    /// The mask of nodes `a` and `b` (0 if `b` is not in `a`'s row).
    #[inline(always)]
    fn get(&self, a: u32, b: u32) -> u32 {
        let (start, end) = (
            self.offsets[a as usize] as usize,
            self.offsets[a as usize + 1] as usize,
        );
        let row = &self.columns[start..end];
        match row.iter().position(|&node| node == b) {
            Some(n) => u32::from(self.masks[start + n]),
            None => 0,
        }
    }
}

/// Sorts `entries` by node and merges the masks of each node.
fn merged(mut entries: Vec<(u32, u16)>) -> Vec<(u32, u16)> {
    entries.sort_unstable_by_key(|&(b, _)| b);
    entries.dedup_by(|next, kept| {
        let same = next.0 == kept.0;
        if same {
            kept.1 |= next.1;
        }
        same
    });
    entries
}

impl NeighbourMasks {
    /// The masks of `topology`'s triangles laid out in leaf order `order` (leaf position `k`
    /// holds triangle `order[k]`, leaf `k / 4` lane `k % 4`).
    pub(crate) fn new(topology: &Topology, order: &[u32]) -> Self {
        let faces = topology.face_count();
        let vertex_faces = csr(
            topology.vertex_count(),
            (0..faces as u32).flat_map(|f| topology.face(f as usize).iter().map(move |&v| (v, f))),
        );
        let face_positions = csr(
            faces,
            order
                .iter()
                .enumerate()
                .map(|(k, &t)| (topology.triangle_faces[t as usize], k as u32)),
        );
        let leaf_count = order.len().div_ceil(WIDTH);
        let per_leaf: Vec<Vec<(u32, u16)>> = (0..leaf_count)
            .into_par_iter()
            .with_min_len(LEAVES_PER_TASK)
            .map(|a| {
                let mut found: Vec<(u32, u16)> = Vec::new();
                let items = a * WIDTH..(a * WIDTH + WIDTH).min(order.len());
                for (i, k) in items.enumerate() {
                    let face = topology.triangle_faces[order[k] as usize];
                    for &v in topology.face(face as usize) {
                        for &g in vertex_faces.row(v as usize) {
                            for &position in face_positions.row(g as usize) {
                                let (b, j) = (position as usize / WIDTH, position as usize % WIDTH);
                                if b >= a {
                                    found.push((b as u32, 1 << (WIDTH * i + j)));
                                }
                            }
                        }
                    }
                }
                merged(found)
            })
            .collect();
        Self {
            leaves: Table::of_rows(per_leaf),
        }
    }

    /// The child pairs of nodes `a ≤ b` of `level` (bits `4i + j`) that may hold a pair of
    /// triangles whose faces share no welded vertex: the pairs the check must descend.
    #[inline(always)]
    pub(crate) fn wanted(&self, level: u32, a: u32, b: u32) -> u32 {
        if level == 0 {
            !self.leaves.get(a, b)
        } else {
            u32::MAX
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;
    use crate::topology::FaceList;
    use glam::Vec3;

    /// Faces of 3 to 6 corners over nearby vertices (so many share one), in general position.
    fn topology(seed: u64, vertices: usize, faces: usize) -> Topology {
        let mut rng = Lcg(seed);
        let mut next = |n: usize| rng.below(n as u64) as u32;
        let (mut sizes, mut indices) = (Vec::new(), Vec::new());
        for _ in 0..faces {
            let size = 3 + next(4);
            let mut v = next(vertices);
            for _ in 0..size {
                indices.push(v);
                v = (v + 1 + next(5)) % vertices as u32;
            }
            sizes.push(size);
        }
        let positions: Vec<Vec3> = (0..vertices)
            .map(|_| Vec3::new(next(1000) as f32, next(1000) as f32, next(1000) as f32))
            .collect();
        let faces = FaceList {
            sizes: Some(&sizes),
            indices: &indices,
        };
        Topology::build(&positions, faces, -1.0).expect("topology")
    }

    #[test]
    fn masks_are_exactly_the_pairs_of_faces_sharing_a_vertex() {
        for (seed, vertices, faces) in [(1, 40, 30), (2, 200, 150), (3, 9, 20), (4, 500, 37)] {
            let topology = topology(seed, vertices, faces);
            let count = topology.triangles.len();
            // Some scrambled leaf order.
            let mut order: Vec<u32> = (0..count as u32).collect();
            order.sort_by_key(|&t| (t.wrapping_mul(2654435761) >> 7) % 1013);
            let masks = NeighbourMasks::new(&topology, &order);
            let related = |k: usize, l: usize| {
                let [f, g] = [k, l].map(|p| topology.triangle_faces[order[p] as usize] as usize);
                let shared = topology
                    .face(f)
                    .iter()
                    .any(|v| topology.face(g).contains(v));
                f == g || shared
            };
            let leaves = count.div_ceil(WIDTH) as u32;
            for a in 0..leaves {
                for b in a..leaves {
                    let mut expected = 0u32;
                    for i in 0..WIDTH {
                        for j in 0..WIDTH {
                            let (k, l) = (a as usize * WIDTH + i, b as usize * WIDTH + j);
                            if k < count && l < count && related(k, l) {
                                expected |= 1 << (WIDTH * i + j);
                            }
                        }
                    }
                    assert_eq!(!masks.wanted(0, a, b), expected, "seed {seed}: {a}, {b}");
                }
            }
        }
    }
}
