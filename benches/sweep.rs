//! Broad-phase build and query time on the two CCD simulation meshes (rod-twist: 39,940
//! vertices; armadillo-rollers: 12,135), the motion between their two PLY frames, on 1 and 2
//! threads; and the static mode (triangle pairs of one frame) the intersection check uses.
//!
//! `cargo bench --bench sweep`

#[path = "../tests/ccd_mesh/mod.rs"]
mod ccd_mesh;

use criterion::{Criterion, criterion_group, criterion_main};
use deltamush::ccd::broad::{overlapping_triangle_pairs, swept_candidates, triangle_edges};

fn broad_phase(c: &mut Criterion) {
    let mut group = c.benchmark_group("broad_phase");
    group.sample_size(20);
    for name in ccd_mesh::SCENES {
        let scene = ccd_mesh::load_scene(name);
        let edges = triangle_edges(&scene.triangles);
        let mesh = scene.swept(&edges);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let found = pool.install(|| swept_candidates(&mesh, 0.0, false));
            println!(
                "{name}: {} vertices, {} triangles, {} edges -> {} vf + {} ee candidates",
                scene.start.len(),
                scene.triangles.len(),
                edges.len(),
                found.vertex_face.len(),
                found.edge_edge.len()
            );
            group.bench_function(format!("{name}/swept/{threads}t"), |b| {
                b.iter(|| pool.install(|| swept_candidates(&mesh, 0.0, false)))
            });
            group.bench_function(format!("{name}/static/{threads}t"), |b| {
                b.iter(|| {
                    pool.install(|| overlapping_triangle_pairs(&scene.start, &scene.triangles, 0.0))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, broad_phase);
criterion_main!(benches);
