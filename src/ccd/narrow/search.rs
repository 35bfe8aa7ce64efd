//! Tight-Inclusion's breadth-first root finder over `[0, 1]^3` (notes section 1.6).
//!
//! Boxes are processed level by level (a level is the number of bisections), each level in
//! increasing `t.lower`. All boxes of one level have the same widths, so the first box of a
//! level that may hold a contact has the smallest `t.lower` of everything not yet excluded:
//! every answer returns that value, which is why the time of impact is never late.

use glam::DVec3;

use super::filter::{numerical_error, parameter_tolerances};
use super::inclusion::{BoxTest, Motion, ParamBox, all_le};
use super::primitive::Primitive;
use super::{CcdOptions, CcdResult};

/// Runs the search for the query `start -> end` and returns its conservative answer.
pub fn breadth_first(
    primitive: Primitive,
    start: &[DVec3; 4],
    end: &[DVec3; 4],
    options: &CcdOptions,
) -> CcdResult {
    let eps = numerical_error(primitive, start, end, options.min_separation);
    let search = Search {
        motion: Motion::new(primitive, start, end),
        slack: eps + DVec3::splat(options.min_separation),
        domain_tolerance: parameter_tolerances(primitive, start, end, options.tolerance),
        options: *options,
    };
    search.run()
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
    fn run(&self) -> CcdResult {
        let mut state = State {
            refine: 0,
            toi_skip: f64::INFINITY,
        };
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
                match self.visit(b, &mut level, &mut state) {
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
    fn visit(&self, b: &ParamBox, level: &mut Level, state: &mut State) -> Step {
        state.refine += 1;
        let test: BoxTest = self.motion.test(b, self.slack);
        if !test.zero_in {
            return Step::Discard;
        }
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
        let axis = self.split_axis(b);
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

    /// `argmax width_i / tol_i` over the axes still wider than their tolerance.
    fn split_axis(&self, b: &ParamBox) -> usize {
        let ratio = b.widths() / self.domain_tolerance;
        let wide = b.widths().cmpgt(self.domain_tolerance);
        (0..3)
            .filter(|&i| wide.test(i))
            .fold(None, |best: Option<usize>, i| match best {
                Some(j) if ratio[j] >= ratio[i] => Some(j),
                _ => Some(i),
            })
            .unwrap_or(0)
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

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn point_through_triangle_hits_no_later_than_the_crossing() {
        let (start, end) = falling_point(1.0);
        let r = breadth_first(Primitive::VertexFace, &start, &end, &CcdOptions::default());
        assert!(r.hit);
        assert!(r.toi <= 0.5 && r.toi > 0.5 - 1e-5, "toi = {}", r.toi);
    }

    #[test]
    fn point_stopping_short_of_the_triangle_misses() {
        let (start, end) = falling_point(2.5);
        let r = breadth_first(Primitive::VertexFace, &start, &end, &CcdOptions::default());
        assert_eq!(r, CcdResult::MISS);
    }

    #[test]
    fn t_max_before_the_crossing_misses_and_the_cap_answers_a_lower_bound() {
        let (start, end) = falling_point(1.0);
        let early = CcdOptions {
            t_max: 0.25,
            ..CcdOptions::default()
        };
        assert!(!breadth_first(Primitive::VertexFace, &start, &end, &early).hit);
        let capped = CcdOptions {
            max_iterations: 5,
            ..CcdOptions::default()
        };
        let r = breadth_first(Primitive::VertexFace, &start, &end, &capped);
        assert!(r.hit && r.toi <= 0.5 && r.output_tolerance > capped.tolerance);
    }
}
