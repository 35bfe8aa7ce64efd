//! An order of items for a [`crate::ccd::box_tree::BoxTree`] laid out once and refitted many
//! times: recursive median splits of the items' centres, each at a power of two, so that every
//! aligned run of `2^k` items (every node of the tree, whose children are aligned runs of
//! `4^l` items) is one cell of the splits: compact, unlike a run of the Morton order that
//! crosses a large cell's boundary. Slower to make than the Morton order (a selection per
//! cell), which is why the per-frame trees keep that one.

use glam::Vec3A;

/// Items per cell below which a split runs on the calling thread.
const PARALLEL_ITEMS: usize = 4096;

/// An item's centre with its id, moved together (no lookup per comparison).
#[derive(Clone, Copy, Debug)]
struct Item {
    centre: Vec3A,
    id: u32,
}

/// The item ids `0..centres.len()` in the split order of their centres (see the module
/// documentation); ties broken by id, so the order depends only on the centres.
pub fn split_order(centres: &[Vec3A]) -> Vec<u32> {
    let mut items: Vec<Item> = (centres.iter().enumerate())
        .map(|(id, &centre)| Item {
            centre,
            id: id as u32,
        })
        .collect();
    split(&mut items, centres.len().next_power_of_two());
    items.into_iter().map(|item| item.id).collect()
}

/// Orders `items`, a run of at most `capacity` (a power of two) items starting at a multiple
/// of `capacity`: the first `capacity / 2` are those of lowest centre along the axis on which
/// the centres spread most, and each half is ordered in the same way.
fn split(items: &mut [Item], capacity: usize) {
    let half = capacity / 2;
    if items.len() <= 1 {
        return;
    }
    if items.len() <= half {
        return split(items, half);
    }
    let axis = widest_axis(items);
    items.select_nth_unstable_by(half, |a, b| {
        let (x, y) = (a.centre[axis], b.centre[axis]);
        x.total_cmp(&y).then(a.id.cmp(&b.id))
    });
    let (low, high) = items.split_at_mut(half);
    if capacity >= PARALLEL_ITEMS {
        rayon::join(|| split(low, half), || split(high, half));
    } else {
        split(low, half);
        split(high, half);
    }
}

/// The axis along which the centres of `items` spread most.
fn widest_axis(items: &[Item]) -> usize {
    let (min, max) = items.iter().fold(
        (Vec3A::INFINITY, Vec3A::NEG_INFINITY),
        |(min, max), item| (min.min(item.centre), max.max(item.centre)),
    );
    let extent = (max - min).to_array();
    (0..3).fold(0, |best, axis| {
        if extent[axis] > extent[best] {
            axis
        } else {
            best
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    /// Pseudo-random centres.
    fn centres(n: usize, seed: u64) -> Vec<Vec3A> {
        let mut rng = Lcg(seed);
        let mut unit = || (rng.next_u64() >> 40) as f32 / (1u64 << 24) as f32;
        (0..n)
            .map(|_| Vec3A::new(unit() * 10.0, unit(), unit() * 3.0))
            .collect()
    }

    #[test]
    fn a_permutation_whose_aligned_runs_are_split_cells() {
        for n in [0, 1, 2, 3, 5, 16, 17, 100, 1000, 5000] {
            let centres = centres(n, n as u64);
            let order = split_order(&centres);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n as u32).collect::<Vec<_>>(), "n = {n}");
            assert_eq!(order, split_order(&centres), "deterministic, n = {n}");
            // Each aligned pair of runs of 2^k is split along one axis: no centre of the
            // first run lies beyond every centre of the second along that axis, for some axis.
            for size in (0..13).map(|k| 1usize << k).filter(|&s| s < n) {
                for start in (0..n).step_by(2 * size).filter(|&s| s + size < n) {
                    let low = &order[start..start + size];
                    let high = &order[start + size..(start + 2 * size).min(n)];
                    let separated = (0..3).any(|axis| {
                        let along = |id: &u32| centres[*id as usize][axis];
                        let low_max = low.iter().map(along).fold(f32::NEG_INFINITY, f32::max);
                        let high_min = high.iter().map(along).fold(f32::INFINITY, f32::min);
                        low_max <= high_min
                    });
                    assert!(separated, "n = {n}, run {start} of {size}");
                }
            }
        }
    }
}
