//! The root finders over `[0, 1]^3`: Tight-Inclusion's breadth-first search (notes section
//! 1.6) and an earliest-first search that gives the same hit/miss answer with fewer boxes.
//!
//! Both bisect boxes the same way (the split axis depends only on the box widths), discard a
//! box only when its inclusion excludes 0, and stop at a *terminal* box: one that may hold a
//! contact and is small enough in co-domain (`true_tol <= tolerance`), lies wholly inside the
//! slack (`box_in`), or is small enough in domain. Without the iteration cap both answer
//! "hit" exactly when the bisection tree has a terminal box; they differ in the order they
//! visit it, hence in the time of impact they return and in how many boxes they test.
//!
//! - Breadth-first: level by level (a level is the number of bisections), each level in
//!   increasing `t.lower`. All boxes of a level have the same widths, so the first box of a
//!   level that may hold a contact has the smallest `t.lower` of everything not yet excluded:
//!   every answer returns that value, which is why the time of impact is never late.
//! - Earliest-first: the box with the smallest `t.lower` of the frontier goes next (a heap for
//!   boxes that start later, a stack, deepest first, for those that start at the current
//!   minimum). Its `t.lower` is a lower bound of the earliest contact, so the first terminal
//!   box ends the search. Resting and sliding
//!   contacts (a continuum of roots) end after one descent instead of a whole level.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::DVec3;

use super::filter::{numerical_error, parameter_tolerances};
use super::inclusion::{Inclusion, Motion, ParamBox, all_le};
use super::primitive::Primitive;
use super::{CcdOptions, CcdResult};

/// The order in which the root finder visits boxes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SearchOrder {
    /// Tight-Inclusion's level-by-level search with its per-level bookkeeping.
    BreadthFirst,
    /// Smallest `t.lower` first, deeper first on ties (the default: same answers without the
    /// cap, fewer boxes on hits).
    EarliestFirst,
}

/// Runs the search for the query `start -> end` and returns its conservative answer.
pub fn find_root(
    primitive: Primitive,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    options: &CcdOptions,
    order: SearchOrder,
) -> CcdResult {
    let eps = numerical_error(primitive, start, end, options.min_separation);
    let search = Search {
        motion: Motion::new(primitive, start, end),
        slack: eps + DVec3::splat(options.min_separation),
        domain_tolerance: parameter_tolerances(primitive, start, end, options.tolerance),
        options: *options,
    };
    match order {
        SearchOrder::BreadthFirst => search.breadth_first(),
        SearchOrder::EarliestFirst => search.earliest_first(),
    }
}

/// A box waiting in the earliest-first queue: its lower corner and level (its widths are the
/// level's, see [`LevelWidths`]), ordered so the max-heap pops the smallest `t.lower`, then the
/// deepest level.
struct Pending {
    lo: DVec3,
    level: u32,
}

/// Box widths and split axis of every level. Every box of a level has the same widths, since
/// the split axis depends only on the widths and the domain tolerances; so a queued box needs
/// only its lower corner and level.
#[derive(Default)]
struct LevelWidths {
    widths: Vec<DVec3>,
    /// Split axis of each level; `None` when no axis can be halved exactly any more.
    axes: Vec<Option<usize>>,
}

/// Smallest width that is still halved (2^-52): ends stay multiples of 2^-53 in `[0, 1]`,
/// which f64 holds exactly, so `lo + width` and the midpoint are exact.
const MIN_SPLIT_WIDTH: f64 = f64::EPSILON;

impl LevelWidths {
    /// Back to level 0 alone (the unit box), keeping the lists' room.
    fn reset(&mut self) {
        self.widths.clear();
        self.widths.push(DVec3::ONE);
        self.axes.clear();
    }

    /// Widths of the boxes of `level` (levels are reached one at a time, from 0).
    fn width(&self, level: u32) -> DVec3 {
        self.widths[level as usize]
    }

    /// Split axis of `level`, extending the table to `level + 1`.
    fn axis(&mut self, level: u32, domain_tolerance: DVec3) -> Option<usize> {
        let level = level as usize;
        while self.axes.len() <= level {
            let w = self.widths[self.axes.len()];
            let axis = Some(split_axis(w, domain_tolerance)).filter(|&a| w[a] >= MIN_SPLIT_WIDTH);
            let mut halved = w;
            if let Some(a) = axis {
                halved[a] *= 0.5;
            }
            self.axes.push(axis);
            self.widths.push(halved);
        }
        self.axes[level]
    }
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Pending {}

impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Pending {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .lo
            .x
            .total_cmp(&self.lo.x)
            .then(self.level.cmp(&other.level))
    }
}

/// The lists of an earliest-first search, kept from one query to the next on each thread:
/// the sweep runs thousands of queries inside its event loops, which allocate nothing else
/// per step, and two loops side by side slowed each other while their steps allocated.
#[derive(Default)]
struct SearchLists {
    levels: LevelWidths,
    /// Boxes starting later than the current minimum `t.lower`.
    later: BinaryHeap<Pending>,
    /// Boxes starting at the current minimum, deepest on top.
    same_t: Vec<Pending>,
}

/// Boxes of room the later heap keeps between queries (1 MiB). The levels and the stack
/// hold at most a few hundred entries (one level per exact halving of an axis), but the heap
/// grows with the iterations, which a large cap (or none) lets run into the millions: a
/// thread must not hold that much after such a query.
const KEPT_LATER: usize = 1 << 15;

impl SearchLists {
    /// Empty lists (level 0 alone), keeping their room up to [`KEPT_LATER`].
    fn reset(&mut self) {
        self.levels.reset();
        self.later.clear();
        self.later.shrink_to(KEPT_LATER);
        self.same_t.clear();
    }
}

thread_local! {
    /// This thread's [`SearchLists`].
    static SEARCH_LISTS: RefCell<SearchLists> = RefCell::default();
}

/// The fixed data of one search.
struct Search {
    motion: Motion,
    slack: DVec3,
    domain_tolerance: DVec3,
    options: CcdOptions,
}

/// What the current level has seen so far.
struct Level {
    /// `t.lower` and co-domain precision of the first box of the level not excluded.
    first: Option<(f64, f64)>,
    /// No box of the level that may hold a contact was wider than the tolerance so far.
    less_tol: bool,
}

/// Bookkeeping across levels.
struct State {
    refine: u64,
    /// Smallest `t.lower` of boxes set aside as small enough while the level went on.
    toi_skip: f64,
}

/// What to do with one box after its test.
enum Step {
    Done(CcdResult),
    Discard,
    Split,
}

impl Search {
    /// Earliest-first search: stops at the first terminal box, the iteration cap, or a box
    /// that cannot be bisected, always at the smallest `t.lower` not yet excluded.
    fn earliest_first(&self) -> CcdResult {
        SEARCH_LISTS.with_borrow_mut(|lists| {
            let result = self.earliest_first_in(lists);
            lists.reset();
            result
        })
    }

    /// [`Self::earliest_first`] in the given lists (emptied first).
    fn earliest_first_in(&self, lists: &mut SearchLists) -> CcdResult {
        lists.reset();
        let SearchLists {
            levels,
            later,
            same_t,
        } = lists;
        // Boxes whose t.lower is the current minimum wait on `same_t` (deepest on top); later
        // ones in the heap. Every box on `same_t` is a minimum of the whole frontier.
        same_t.push(Pending {
            lo: DVec3::ZERO,
            level: 0,
        });
        let mut refine = 0_u64;
        let cap = self.options.max_iterations;
        let mut inclusion = Inclusion::new(self.motion);
        while let Some(Pending { lo, level }) = same_t.pop().or_else(|| later.pop()) {
            refine += 1;
            let width = levels.width(level);
            let b = ParamBox { lo, hi: lo + width };
            let Some(test) = inclusion.test(&b, self.slack) else {
                continue;
            };
            let precision = test.true_tol.max_element().max(self.options.tolerance);
            let terminal = test.within(self.options.tolerance)
                || test.box_in
                || all_le(width, self.domain_tolerance);
            let axis = levels.axis(level, self.domain_tolerance);
            let (Some(axis), false) = (axis, terminal || (cap > 0 && refine > cap)) else {
                return CcdResult::hit_at(lo.x, precision);
            };
            let mut high = b;
            high.lo[axis] += 0.5 * width[axis];
            if self.in_domain(&high, axis) {
                let pending = Pending {
                    lo: high.lo,
                    level: level + 1,
                };
                if axis == 0 {
                    later.push(pending);
                } else {
                    same_t.push(pending);
                }
            }
            // The lower half keeps the parent's t.lower one level deeper: it goes next.
            same_t.push(Pending {
                lo,
                level: level + 1,
            });
        }
        CcdResult::MISS
    }

    /// Tight-Inclusion's breadth-first search, with its per-level bookkeeping.
    fn breadth_first(&self) -> CcdResult {
        let mut state = State {
            refine: 0,
            toi_skip: f64::INFINITY,
        };
        let mut inclusion = Inclusion::new(self.motion);
        let mut current = vec![ParamBox::UNIT];
        let mut next = Vec::new();
        while !current.is_empty() {
            let mut level = Level {
                first: None,
                less_tol: true,
            };
            for b in &current {
                if b.t_lower() >= state.toi_skip {
                    continue;
                }
                match self.visit(b, &mut inclusion, &mut level, &mut state) {
                    Step::Done(result) => return result,
                    Step::Discard => {}
                    Step::Split => {
                        if !self.split(b, &mut next) {
                            let (toi, precision) = level.first.unwrap_or((b.t_lower(), 0.0));
                            return CcdResult::hit_at(toi, precision.max(self.options.tolerance));
                        }
                    }
                }
            }
            std::mem::swap(&mut current, &mut next);
            next.clear();
            current.sort_by(|a, b| a.t_lower().total_cmp(&b.t_lower()));
        }
        if state.toi_skip.is_finite() {
            CcdResult::hit_at(state.toi_skip, self.options.tolerance)
        } else {
            CcdResult::MISS
        }
    }

    /// Tests one box and decides its fate (the body of the loop of notes section 1.6).
    fn visit(
        &self,
        b: &ParamBox,
        inclusion: &mut Inclusion,
        level: &mut Level,
        state: &mut State,
    ) -> Step {
        state.refine += 1;
        let Some(test) = inclusion.test(b, self.slack) else {
            return Step::Discard;
        };
        let tolerance = self.options.tolerance;
        let precision = test.true_tol.max_element().max(tolerance);
        let (first_toi, first_precision) = *level.first.get_or_insert((b.t_lower(), precision));
        let tol_cond = test.within(tolerance);
        level.less_tol &= tol_cond;
        let small_domain = all_le(b.widths(), self.domain_tolerance);
        if small_domain || level.less_tol {
            return Step::Done(CcdResult::hit_at(first_toi, precision));
        }
        let cap = self.options.max_iterations;
        if cap > 0 && state.refine > cap {
            return Step::Done(CcdResult::hit_at(first_toi, first_precision));
        }
        if tol_cond || test.box_in {
            state.toi_skip = state.toi_skip.min(b.t_lower());
            return Step::Discard;
        }
        Step::Split
    }

    /// Pushes the halves of `b` that meet the domain onto `next`; `false` if `b` cannot be
    /// bisected any more.
    fn split(&self, b: &ParamBox, next: &mut Vec<ParamBox>) -> bool {
        let axis = split_axis(b.widths(), self.domain_tolerance);
        let Some((low, high)) = b.bisect(axis) else {
            return false;
        };
        for half in [high, low] {
            if self.in_domain(&half, axis) {
                next.push(half);
            }
        }
        true
    }

    /// Whether a half produced by a split along `axis` can meet the domain: its time interval
    /// starts by `t_max`, and for vertex-face its lower `(u, v)` corner lies in the triangle.
    fn in_domain(&self, half: &ParamBox, axis: usize) -> bool {
        match axis {
            0 => half.t_lower() <= self.options.t_max,
            _ => !self.motion.primitive.has_triangle_domain() || half.lo.y + half.lo.z <= 1.0,
        }
    }
}

/// `argmax width_i / tol_i` over the axes still wider than their tolerance (0 if none).
fn split_axis(widths: DVec3, domain_tolerance: DVec3) -> usize {
    let ratio = widths / domain_tolerance;
    let wide = widths.cmpgt(domain_tolerance);
    (0..3)
        .filter(|&i| wide.test(i))
        .fold(None, |best: Option<usize>, i| match best {
            Some(j) if ratio[j] >= ratio[i] => Some(j),
            _ => Some(i),
        })
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_lists_give_back_a_large_heap_and_start_at_level_zero() {
        let mut lists = SearchLists::default();
        lists.reset();
        let box_at = |i: u32| Pending {
            lo: DVec3::splat(f64::from(i) * 1e-6),
            level: i % 7,
        };
        lists.later.extend((0..4 * KEPT_LATER as u32).map(box_at));
        lists.same_t.extend((0..100).map(box_at));
        lists.levels.axis(40, DVec3::splat(1e-9));
        lists.reset();
        assert!(lists.later.is_empty() && lists.same_t.is_empty());
        assert!(lists.later.capacity() <= KEPT_LATER);
        assert_eq!(lists.levels.widths, [DVec3::ONE]);
        assert!(lists.levels.axes.is_empty());
    }

    fn falling_point(height: f64) -> ([DVec3; 4], [DVec3; 4]) {
        let start = [
            DVec3::new(0.25, 0.25, height),
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
        ];
        let mut end = start;
        end[0].z = height - 2.0;
        (start, end)
    }

    const ORDERS: [SearchOrder; 2] = [SearchOrder::BreadthFirst, SearchOrder::EarliestFirst];

    fn solve(
        start: &[DVec3; 4],
        end: &[DVec3; 4],
        o: &CcdOptions,
        order: SearchOrder,
    ) -> CcdResult {
        find_root(Primitive::VertexFace, start, end, o, order)
    }

    #[test]
    fn point_through_triangle_hits_no_later_than_the_crossing() {
        let (start, end) = falling_point(1.0);
        for order in ORDERS {
            let r = solve(&start, &end, &CcdOptions::default(), order);
            assert!(r.hit);
            assert!(
                r.toi <= 0.5 && r.toi > 0.5 - 1e-5,
                "{order:?}: toi = {}",
                r.toi
            );
        }
    }

    #[test]
    fn point_stopping_short_of_the_triangle_misses() {
        let (start, end) = falling_point(2.5);
        for order in ORDERS {
            let r = solve(&start, &end, &CcdOptions::default(), order);
            assert_eq!(r, CcdResult::MISS, "{order:?}");
        }
    }

    #[test]
    fn t_max_before_the_crossing_misses_and_the_cap_answers_a_lower_bound() {
        let (start, end) = falling_point(1.0);
        let early = CcdOptions {
            t_max: 0.25,
            ..CcdOptions::default()
        };
        let capped = CcdOptions {
            max_iterations: 5,
            ..CcdOptions::default()
        };
        for order in ORDERS {
            assert!(!solve(&start, &end, &early, order).hit, "{order:?}");
            let r = solve(&start, &end, &capped, order);
            assert!(r.hit && r.toi <= 0.5 && r.output_tolerance > capped.tolerance);
        }
    }
}
