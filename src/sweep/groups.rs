//! Independent groups of a sweep's pairs. An event freezes the vertices of its pair and
//! changes only the pairs that hold one of them, so pairs that are not linked through shared
//! vertices, directly or through other pairs, never affect each other's events. Each group
//! of whole linked components can run its own event loop, in parallel with the others, and
//! the events and stop times are those of one loop over all pairs.

use std::sync::atomic::AtomicU32;
use std::sync::atomic::Ordering::Relaxed;

use rayon::prelude::*;

use crate::sweep::pairs::Pair;

/// The pairs flagged in `active` (indices into `pairs`), split into at most `bins` groups,
/// each a union of whole linked components, balanced by pair count (largest component first
/// into the group with fewest pairs). Each group lists its pair indices in increasing order;
/// empty groups are left out. The split depends only on the inputs and `bins` (the links are
/// made in parallel, but each component's representative is its least vertex whatever their
/// order).
pub fn independent_groups(
    vertex_count: usize,
    pairs: &[Pair],
    active: &[bool],
    bins: usize,
) -> Vec<Vec<u32>> {
    let links = VertexLinks::new(vertex_count);
    let active: Vec<u32> = (0..pairs.len() as u32)
        .into_par_iter()
        .filter(|&i| active[i as usize])
        .collect();
    active.par_iter().for_each(|&i| {
        let [a, rest @ ..] = pairs[i as usize].vertices;
        for b in rest {
            links.join(a, b);
        }
    });
    let roots: Vec<u32> = active
        .par_iter()
        .map(|&i| links.root(pairs[i as usize].vertices[0]))
        .collect();
    let (bin_of_root, load) = assign_bins(vertex_count, &roots, bins.max(1));
    let mut groups: Vec<Vec<u32>> = load.iter().map(|&n| Vec::with_capacity(n)).collect();
    for (&i, &root) in active.iter().zip(&roots) {
        groups[bin_of_root[root as usize] as usize].push(i);
    }
    groups.retain(|g| !g.is_empty());
    groups
}

/// Per root vertex, the bin its component goes to: components by decreasing size (ties by
/// root), each into the bin holding the fewest pairs so far (ties by bin index); and the
/// pairs each bin holds.
fn assign_bins(vertex_count: usize, roots: &[u32], bins: usize) -> (Vec<u32>, Vec<usize>) {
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
    (bin_of_root, load)
}

/// Union-find over vertices that threads may link at the same time. A link puts the larger of
/// two roots under the smaller (a compare-and-swap on the root, retried if another link got
/// there first), so every vertex's parent is at most the vertex and each component's root
/// ends as its least vertex, whatever the order of the links. Finds halve the paths with
/// plain stores: a store only points a vertex that is no longer a root at one of its
/// ancestors, which stays correct whatever other threads do meanwhile.
struct VertexLinks {
    parent: Vec<AtomicU32>,
}

impl VertexLinks {
    /// Every vertex on its own.
    fn new(vertex_count: usize) -> Self {
        Self {
            parent: (0..vertex_count as u32)
                .into_par_iter()
                .map(AtomicU32::new)
                .collect(),
        }
    }

    /// The representative of `v`'s component (final once every link is made).
    fn root(&self, mut v: u32) -> u32 {
        loop {
            let parent = self.parent[v as usize].load(Relaxed);
            if parent == v {
                return v;
            }
            let grandparent = self.parent[parent as usize].load(Relaxed);
            if grandparent != parent {
                self.parent[v as usize].store(grandparent, Relaxed);
            }
            v = grandparent;
        }
    }

    /// Links the components of `a` and `b`.
    fn join(&self, a: u32, b: u32) {
        loop {
            let (a, b) = (self.root(a), self.root(b));
            if a == b {
                return;
            }
            let (low, high) = (a.min(b), a.max(b));
            let linked = self.parent[high as usize].compare_exchange(high, low, Relaxed, Relaxed);
            if linked.is_ok() {
                return;
            }
        }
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

    #[test]
    fn links_made_in_parallel_give_each_component_its_least_vertex() {
        // Random links among 3,000 vertices (one large component, many small ones and single
        // vertices), made on two threads, against the least labels a plain fixed point spreads.
        let mut rng = crate::test_rng::Lcg(7);
        let count = 3000u32;
        let links: Vec<[u32; 2]> = (0..2500)
            .map(|_| [0, 0].map(|_| rng.below(u64::from(count)) as u32))
            .collect();
        let mut least: Vec<u32> = (0..count).collect();
        loop {
            let mut changed = false;
            for &[a, b] in &links {
                let low = least[a as usize].min(least[b as usize]);
                for v in [a, b] {
                    changed |= least[v as usize] != low;
                    least[v as usize] = low;
                }
            }
            if !changed {
                break;
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for _ in 0..20 {
            let shared = VertexLinks::new(count as usize);
            pool.install(|| links.par_iter().for_each(|&[a, b]| shared.join(a, b)));
            let roots: Vec<u32> = (0..count).map(|v| shared.root(v)).collect();
            assert_eq!(roots, least);
        }
    }
}
