//! Independent groups of a sweep's pairs. An event freezes the vertices of its pair and
//! changes only the pairs that hold one of them, so pairs that are not linked through shared
//! vertices, directly or through other pairs, never affect each other's events. Each group
//! of whole linked components can run its own event loop, in parallel with the others, and
//! the events and stop times are those of one loop over all pairs.

use crate::sweep::pairs::Pair;

/// The pairs flagged in `active` (indices into `pairs`), split into at most `bins` groups,
/// each a union of whole linked components, balanced by pair count (largest component first
/// into the group with fewest pairs). Each group lists its pair indices in increasing order;
/// empty groups are left out. The split depends only on the inputs and `bins`.
pub fn independent_groups(
    vertex_count: usize,
    pairs: &[Pair],
    active: &[bool],
    bins: usize,
) -> Vec<Vec<u32>> {
    let mut links = VertexLinks::new(vertex_count);
    let active_pairs = || (0..pairs.len()).filter(|&i| active[i]);
    for i in active_pairs() {
        let [a, rest @ ..] = pairs[i].vertices;
        for b in rest {
            links.join(a, b);
        }
    }
    let roots: Vec<u32> = active_pairs()
        .map(|i| links.root(pairs[i].vertices[0]))
        .collect();
    let bin_of_root = assign_bins(vertex_count, &roots, bins.max(1));
    let mut groups = vec![Vec::new(); bins.max(1)];
    for (i, &root) in active_pairs().zip(&roots) {
        groups[bin_of_root[root as usize] as usize].push(i as u32);
    }
    groups.retain(|g| !g.is_empty());
    groups
}

/// Per root vertex, the bin its component goes to: components by decreasing size (ties by
/// root), each into the bin holding the fewest pairs so far (ties by bin index).
fn assign_bins(vertex_count: usize, roots: &[u32], bins: usize) -> Vec<u32> {
    let mut size = vec![0usize; vertex_count];
    for &r in roots {
        size[r as usize] += 1;
    }
    let mut components: Vec<u32> = (0..vertex_count as u32)
        .filter(|&r| size[r as usize] > 0)
        .collect();
    components.sort_by_key(|&r| (std::cmp::Reverse(size[r as usize]), r));
    let mut load = vec![0usize; bins];
    let mut bin_of_root = vec![0u32; vertex_count];
    for r in components {
        let lightest = (0..bins).min_by_key(|&b| (load[b], b)).unwrap_or(0);
        load[lightest] += size[r as usize];
        bin_of_root[r as usize] = lightest as u32;
    }
    bin_of_root
}

/// Union-find over vertices (path halving, union by size).
struct VertexLinks {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl VertexLinks {
    /// Every vertex on its own.
    fn new(vertex_count: usize) -> Self {
        Self {
            parent: (0..vertex_count as u32).collect(),
            size: vec![1; vertex_count],
        }
    }

    /// The representative of `v`'s component.
    fn root(&mut self, mut v: u32) -> u32 {
        while self.parent[v as usize] != v {
            let grandparent = self.parent[self.parent[v as usize] as usize];
            self.parent[v as usize] = grandparent;
            v = grandparent;
        }
        v
    }

    /// Links the components of `a` and `b`.
    fn join(&mut self, a: u32, b: u32) {
        let (a, b) = (self.root(a), self.root(b));
        if a == b {
            return;
        }
        let (big, small) = if self.size[a as usize] >= self.size[b as usize] {
            (a, b)
        } else {
            (b, a)
        };
        self.parent[small as usize] = big;
        self.size[big as usize] += self.size[small as usize];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::CollisionKind;

    fn pair(vertices: [u32; 4]) -> Pair {
        Pair {
            kind: CollisionKind::EdgeEdge,
            vertices,
        }
    }

    #[test]
    fn linked_pairs_share_a_group_and_groups_are_balanced() {
        // Components: {0, 1, 3} (linked through vertex 3 and 4), {2}, {4 (inactive)}, {5, 6}.
        let pairs = [
            pair([0, 1, 2, 3]),
            pair([3, 4, 5, 6]),
            pair([10, 11, 12, 13]),
            pair([4, 20, 21, 22]),
            pair([30, 31, 32, 33]),
            pair([33, 34, 35, 36]),
            pair([40, 41, 42, 43]),
        ];
        let active = [true, true, true, true, false, true, true];
        let groups = independent_groups(50, &pairs, &active, 2);
        let all: Vec<u32> = {
            let mut all: Vec<u32> = groups.iter().flatten().copied().collect();
            all.sort();
            all
        };
        assert_eq!(all, vec![0, 1, 2, 3, 5, 6]);
        let group_of = |i: u32| groups.iter().position(|g| g.contains(&i)).unwrap();
        assert_eq!(group_of(0), group_of(1));
        assert_eq!(group_of(1), group_of(3));
        // The 3-pair component fills one bin; the three single pairs go to the other.
        assert_eq!(groups.len(), 2);
        assert_eq!(groups[0], vec![0, 1, 3]);
        assert_eq!(groups[1], vec![2, 5, 6]);
        for g in &groups {
            assert!(g.windows(2).all(|w| w[0] < w[1]));
        }
        assert_eq!(independent_groups(50, &pairs, &active, 1).len(), 1);
        assert!(independent_groups(50, &pairs, &[false; 7], 4).is_empty());
    }
}
