//! One episode of each task's reference solution, alone and as a batch of 64 on 2 threads;
//! cubes_and_bowl's as a batch of 256 on 2 threads, the figure the Python package's batch
//! is compared with (python/benches/batch.py).
//!
//! `cargo bench -p bt-sim --bench episode`

#![allow(clippy::unwrap_used, reason = "benchmarks abort on setup errors")]

use bt_core::prelude::*;
use bt_sim::TaskSimulator;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn reference(task: &str, sim: &TaskSimulator) -> BehaviorTree {
    let path = format!("{}/tasks/solutions/{task}.bt", env!("CARGO_MANIFEST_DIR"));
    import(
        &std::fs::read_to_string(path).unwrap(),
        sim.library(),
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree
}

fn episode(c: &mut Criterion) {
    let mut group = c.benchmark_group("episode");
    for task in ["cubes_and_bowl", "tableware", "trashpicking"] {
        let sim = TaskSimulator::load(task).unwrap();
        let tree = reference(task, &sim);
        group.throughput(Throughput::Elements(1));
        group.bench_function(format!("{task}/single"), |b| {
            b.iter(|| {
                let mut scorer = sim.scorer(None);
                black_box(sim.episode(&tree, &mut scorer).unwrap())
            })
        });
        let batch: Vec<BehaviorTree> = (0..64).map(|_| tree.clone()).collect();
        group.throughput(Throughput::Elements(64));
        group.bench_function(format!("{task}/batch64_2threads"), |b| {
            b.iter(|| black_box(sim.run_batch(&batch, || sim.scorer(None), 2)))
        });
        if task == "cubes_and_bowl" {
            let batch: Vec<BehaviorTree> = (0..256).map(|_| tree.clone()).collect();
            group.throughput(Throughput::Elements(256));
            group.sample_size(20);
            group.bench_function(format!("{task}/batch256_2threads"), |b| {
                b.iter(|| black_box(sim.run_batch(&batch, || sim.scorer(None), 2)))
            });
            group.sample_size(100);
        }
    }
    group.finish();
}

criterion_group!(benches, episode);
criterion_main!(benches);
