//! Bind and evaluate on a 53,514-vertex character and a generated 200,000-vertex tube:
//! 10 and 50 iterations, uniform and cotangent weights, 1 and 2 threads, with plain linear
//! blend skinning of the same pose as the baseline. Run with `cargo bench --bench deformer`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use common::{Tube, bend, load_glb};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use deltamush::Deformer;
use deltamush::settings::{Settings, SkinningMethod, SmoothingWeights};
use deltamush::topology::{DEFAULT_WELD_TOLERANCE, FaceList};
use glam::{Mat4, Vec3};

/// A benchmark scene: a bound deformer factory, a pose and the vertex count.
struct Scene {
    name: &'static str,
    positions: Vec<Vec3>,
    sizes: Option<Vec<u32>>,
    indices: Vec<u32>,
    skin: deltamush::skinning::Skin,
    pose: Vec<Mat4>,
}

impl Scene {
    fn character() -> Self {
        let c = load_glb("MakeHuman_female_game_engine_subdiv1.glb");
        let pose = c.bent_pose(0.3);
        Scene {
            name: "makehuman_53k",
            skin: c.skin(),
            positions: c.positions,
            sizes: None,
            indices: c.indices,
            pose,
        }
    }

    fn tube() -> Self {
        let t = Tube::new(500, 400, 0.3, 0.0);
        Scene {
            name: "tube_200k",
            skin: t.skin(),
            positions: t.positions,
            sizes: Some(t.sizes),
            indices: t.indices,
            pose: bend(1.0).to_vec(),
        }
    }

    fn deformer(&self) -> Deformer {
        let faces = FaceList {
            sizes: self.sizes.as_deref(),
            indices: &self.indices,
        };
        let mut d = Deformer::new(&self.positions, faces, DEFAULT_WELD_TOLERANCE).unwrap();
        d.set_skin(self.skin.clone()).unwrap();
        d
    }
}

fn settings(weights: SmoothingWeights, iterations: u32, threads: u32) -> Settings {
    let mut s = Settings::default();
    s.collisions.enabled = false;
    s.smoothing.weights = weights;
    s.smoothing.iterations = iterations;
    s.thread_count = threads;
    s
}

fn label(weights: SmoothingWeights, iterations: u32, threads: u32) -> String {
    let w = match weights {
        SmoothingWeights::Uniform => "uniform",
        SmoothingWeights::Cotangent => "cotangent",
        SmoothingWeights::EdgeLength => "edge_length",
    };
    format!("{w}/it{iterations}/t{threads}")
}

const WEIGHTS: [SmoothingWeights; 2] = [SmoothingWeights::Uniform, SmoothingWeights::Cotangent];

fn benches(c: &mut Criterion) {
    for scene in [Scene::character(), Scene::tube()] {
        let mut out = vec![Vec3::ZERO; scene.positions.len()];
        let mut group = c.benchmark_group(format!("evaluate/{}", scene.name));
        let mut d = scene.deformer();
        group.bench_function("lbs_only/t1", |b| {
            b.iter(|| {
                d.skin_only(
                    SkinningMethod::LinearBlend,
                    black_box(&scene.pose),
                    &mut out,
                )
                .unwrap()
            })
        });
        for weights in WEIGHTS {
            for iterations in [10, 50] {
                for threads in [1, 2] {
                    d.bind(&settings(weights, iterations, threads)).unwrap();
                    let id = BenchmarkId::from_parameter(label(weights, iterations, threads));
                    group.bench_function(id, |b| {
                        b.iter(|| d.evaluate(black_box(&scene.pose), &mut out).unwrap())
                    });
                }
            }
        }
        group.finish();
        let mut group = c.benchmark_group(format!("bind/{}", scene.name));
        group.bench_function("topology", |b| b.iter(|| black_box(scene.deformer())));
        for weights in WEIGHTS {
            for threads in [1, 2] {
                let s = settings(weights, 10, threads);
                let id = BenchmarkId::from_parameter(label(weights, 10, threads));
                group.bench_function(id, |b| b.iter(|| d.bind(black_box(&s)).unwrap()));
            }
        }
        group.finish();
    }
}

criterion_group! {
    name = deformer;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = benches
}
criterion_main!(deformer);
