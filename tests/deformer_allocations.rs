//! Once warmed up, evaluation allocates nothing: counted by a global allocator that tallies
//! the allocations of the calling thread (with `thread_count = 1` all work runs there).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{Tube, bend};
use deltamush::settings::{Settings, SkinningMethod, SmoothingWeights};
use glam::Vec3;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: defers to the system allocator; only counts calls (a const thread-local `Cell`
// neither allocates nor panics).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from `System`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: `ptr` came from `System` with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn warm_evaluation_allocates_nothing() {
    // The counter sees this thread's allocations.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![0u8; 64]))) > 0);
    let tube = Tube::new(40, 32, 0.3, 0.2);
    for weights in [SmoothingWeights::Uniform, SmoothingWeights::Cotangent] {
        for skinning in [SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion] {
            let mut s = Settings::default();
            s.collisions.enabled = false;
            s.thread_count = 1;
            s.smoothing.weights = weights;
            s.skinning = skinning;
            let mut d = tube.deformer(&s);
            let mut out = vec![Vec3::ZERO; tube.positions.len()];
            let mut skinned = vec![Vec3::ZERO; tube.positions.len()];
            d.evaluate(&bend(0.3), &mut out).unwrap();
            d.skin_only(skinning, &bend(0.5), &mut skinned).unwrap();
            let count = allocations_during(|| {
                for k in 0..5 {
                    d.evaluate(&bend(0.1 * k as f32), &mut out).unwrap();
                    d.evaluate_points(&skinned, &mut out).unwrap();
                    d.skin_only(skinning, &bend(0.2), &mut skinned).unwrap();
                }
            });
            assert_eq!(count, 0, "{weights:?} {skinning:?}");
        }
    }
}
