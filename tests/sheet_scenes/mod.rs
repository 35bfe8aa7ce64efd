//! Sheet scenes shared by the resolver's tests and the separation benchmark: grids of
//! triangles, and random stacks of them lifted by smooth fields.
#![allow(dead_code)]

use deltamush::topology::{FaceList, Topology};
use glam::Vec3;

use crate::test_rng::Lcg;

/// An `n` x `n` grid of quads (as pairs of triangles) on `[0, 1]^2` at height `z`, with its
/// vertex ids starting at `first`.
pub fn sheet(n: u32, z: f32, first: u32) -> (Vec<Vec3>, Vec<u32>) {
    let mut points = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            points.push(Vec3::new(i as f32 / n as f32, j as f32 / n as f32, z));
        }
    }
    let id = |i: u32, j: u32| first + j * (n + 1) + i;
    let mut indices = Vec::new();
    for j in 0..n {
        for i in 0..n {
            indices.extend([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            indices.extend([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (points, indices)
}

/// The topology of a triangle list, without welding.
pub fn topology_of(points: &[Vec3], indices: &[u32]) -> Topology {
    Topology::build(
        points,
        FaceList {
            sizes: None,
            indices,
        },
        -1.0,
    )
    .expect("valid mesh")
}

/// A stack of `count` sheets (each a little rotated, scaled and shifted so no features line
/// up), one above the other at random gaps, each lifted by a smooth field: a shared one plus
/// a part of its own (so neighbouring sheets often move together, as the layers of a body
/// do), and some sheets held still as obstacles. Topology, rest (= mush, free of
/// intersections), full result.
pub fn random_stack(rng: &mut Lcg, count: usize) -> (Topology, Vec<Vec3>, Vec<Vec3>) {
    let mut unit = || rng.unit() as f32;
    let shared = [unit() - 0.5, unit() - 0.5, unit() - 0.5, unit()];
    let (mut rest, mut indices, mut full) = (Vec::new(), Vec::new(), Vec::new());
    let mut z = 0.0;
    for _ in 0..count {
        let n = 5 + (unit() * 4.0) as u32;
        let (angle, scale) = (unit() * 0.3, 0.7 + unit() * 0.3);
        let shift = (unit() * 0.2, unit() * 0.2);
        let own = [unit() - 0.5, unit() - 0.5, unit() - 0.5, unit()];
        let (mix, still) = (unit(), unit() < 0.25);
        let (points, more) = sheet(n, z, rest.len() as u32);
        for p in points {
            let (x, y) = (p.x - 0.5, p.y - 0.5);
            let (c, s) = (angle.cos(), angle.sin());
            let q = Vec3::new(
                0.5 + (c * x - s * y) * scale + shift.0,
                0.5 + (s * x + c * y) * scale + shift.1,
                p.z,
            );
            let field = |f: [f32; 4]| f[3] * 0.8 + f[0] * q.x + f[1] * q.y + f[2] * (q.x * q.y);
            let lift = if still {
                0.0
            } else {
                field(shared) * (1.0 - mix) + field(own) * mix
            };
            rest.push(q);
            full.push(q + Vec3::Z * lift);
        }
        indices.extend(more);
        z += 0.06 + unit() * 0.2;
    }
    (topology_of(&rest, &indices), rest, full)
}

/// The random stacks of the resolver's test and the separation bench, in order: `count` stacks
/// of two to four sheets ([`random_stack`]) from one fixed seed.
pub fn random_stacks(count: usize) -> impl Iterator<Item = (Topology, Vec<Vec3>, Vec<Vec3>)> {
    let mut rng = Lcg(20261221);
    (0..count).map(move |_| {
        let sheets = 2 + rng.below(3) as usize;
        random_stack(&mut rng, sheets)
    })
}
