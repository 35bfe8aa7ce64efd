//! Evaluation allocates nothing once warmed up. A counting global allocator tallies the
//! allocations of every thread (rayon's workers included) while bound deformers evaluate,
//! for each smoothing weight, skinning method and thread count.
//!
//! This file holds a single test, so no other test allocates in this process meanwhile.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::{Tube, bend};
use deltamush::Deformer;
use deltamush::settings::{Settings, SkinningMethod, SmoothingWeights};
use glam::Vec3;

/// Counts every allocation and reallocation, from any thread.
struct CountingAllocator;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; it only counts them (an
// atomic add neither allocates nor panics).
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: `ptr` came from `System` with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations made by any thread while `f` runs.
fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

/// The fewest allocations in any of three windows of five rounds of evaluate,
/// evaluate_points and skin_only (the minimum filters out a stray allocation by the test
/// harness's own threads; an allocation inside evaluation shows up in every window).
fn fewest_allocations(deformer: &mut Deformer, skinning: SkinningMethod, n: usize) -> usize {
    let (mut out, mut skinned) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
    // Warm up: the first evaluations may size lazily grown buffers.
    deformer.evaluate(&bend(0.3), &mut out).unwrap();
    deformer
        .skin_only(skinning, &bend(0.5), &mut skinned)
        .unwrap();
    deformer.evaluate_points(&skinned, &mut out).unwrap();
    (0..3)
        .map(|window| {
            allocations_during(|| {
                for k in 0..5 {
                    let angle = 0.1 * (5 * window + k) as f32;
                    deformer.evaluate(&bend(angle), &mut out).unwrap();
                    deformer.evaluate_points(&skinned, &mut out).unwrap();
                    deformer
                        .skin_only(skinning, &bend(0.2), &mut skinned)
                        .unwrap();
                }
            })
        })
        .min()
        .unwrap()
}

#[test]
fn warm_evaluation_allocates_nothing() {
    // The counter sees allocations.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![0u8; 64]))) > 0);
    let tube = Tube::new(60, 40, 0.3, 0.2);
    for thread_count in [1, 2] {
        for weights in [SmoothingWeights::Uniform, SmoothingWeights::Cotangent] {
            for skinning in [SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion] {
                let mut settings = Settings::default();
                settings.collisions.enabled = false;
                settings.thread_count = thread_count;
                settings.smoothing.weights = weights;
                settings.skinning = skinning;
                let mut deformer = tube.deformer(&settings);
                let count = fewest_allocations(&mut deformer, skinning, tube.positions.len());
                assert_eq!(
                    count, 0,
                    "{count} allocations: {weights:?} {skinning:?} {thread_count} thread(s)"
                );
            }
        }
    }
}
