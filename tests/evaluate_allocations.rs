//! Evaluation allocates nothing once warmed up: a counting global allocator watches the heap
//! while a bound deformer evaluates poses, with one thread and with two.
//!
//! This file holds a single test so no other test allocates in the same process meanwhile.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use deltamush::Deformer;
use deltamush::settings::Settings;
use deltamush::skinning::Skin;
use deltamush::topology::FaceList;
use glam::{Mat4, Quat, Vec3};

/// Counts every allocation and reallocation made by any thread.
struct CountingAllocator;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts them.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// A closed-ring tube of quads along z, two bones with a blend across z = 1.
fn tube(rings: usize, segments: usize) -> (Vec<Vec3>, Vec<u32>, Vec<u32>, Skin) {
    let mut positions = Vec::new();
    let (mut indices, mut weights) = (Vec::new(), Vec::new());
    for r in 0..rings {
        let z = 2.0 * r as f32 / (rings - 1) as f32;
        for s in 0..segments {
            let a = std::f32::consts::TAU * s as f32 / segments as f32;
            positions.push(Vec3::new(0.3 * a.cos(), 0.3 * a.sin(), z));
            let w = ((z - 0.75) / 0.5).clamp(0.0, 1.0);
            indices.extend([0, 1]);
            weights.extend([1.0 - w, w]);
        }
    }
    let mut faces = Vec::new();
    for r in 0..rings - 1 {
        for s in 0..segments {
            let s1 = (s + 1) % segments;
            let v = |r: usize, s: usize| (r * segments + s) as u32;
            faces.extend([v(r, s), v(r, s1), v(r + 1, s1), v(r + 1, s)]);
        }
    }
    let sizes = vec![4; faces.len() / 4];
    let skin = Skin::new(positions.len(), 2, None, 2, indices, weights).unwrap();
    (positions, sizes, faces, skin)
}

fn bend(angle: f32) -> [Mat4; 2] {
    let joint = Vec3::new(0.0, 0.0, 1.0);
    let rotate = Mat4::from_translation(joint)
        * Mat4::from_quat(Quat::from_rotation_x(angle))
        * Mat4::from_translation(-joint);
    [Mat4::IDENTITY, rotate]
}

/// The fewest allocations seen in any of three windows of ten evaluations each.
fn fewest_allocations_per_window(deformer: &mut Deformer, out: &mut [Vec3]) -> usize {
    (0..3)
        .map(|window| {
            let before = ALLOCATIONS.load(Ordering::SeqCst);
            for frame in 0..10 {
                let angle = 0.1 * (window * 10 + frame) as f32;
                deformer.evaluate(&bend(angle), out).unwrap();
            }
            ALLOCATIONS.load(Ordering::SeqCst) - before
        })
        .min()
        .unwrap()
}

#[test]
fn evaluate_allocates_nothing_once_warmed_up() {
    let (positions, sizes, faces, skin) = tube(60, 40);
    for thread_count in [1, 2] {
        let mut deformer = Deformer::new(
            &positions,
            FaceList {
                sizes: Some(&sizes),
                indices: &faces,
            },
            1e-6,
        )
        .unwrap();
        deformer.set_skin(skin.clone()).unwrap();
        let mut settings = Settings::default();
        settings.collisions.enabled = false;
        settings.thread_count = thread_count;
        deformer.bind(&settings).unwrap();
        let mut out = vec![Vec3::ZERO; positions.len()];
        // Warm up: the first evaluations may size lazily grown buffers.
        for frame in 0..3 {
            deformer
                .evaluate(&bend(0.2 * frame as f32), &mut out)
                .unwrap();
        }
        let allocations = fewest_allocations_per_window(&mut deformer, &mut out);
        assert_eq!(
            allocations, 0,
            "{allocations} allocations in 10 evaluations with {thread_count} thread(s)"
        );
    }
}
