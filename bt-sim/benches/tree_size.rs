//! Cost against tree size: one cubes_and_bowl episode of `s( f( grasped "red
//! cube"? idle! ) ... )` with 1,000 to 32,000 fallbacks (3 nodes each), and building the
//! executor of the same trees alone. Both should grow linearly.
//!
//! `cargo bench -p bt-sim --bench tree_size`

#![allow(clippy::unwrap_used, reason = "benchmarks abort on setup errors")]

use bt_core::prelude::*;
use bt_core::tick::Executor;
use bt_sim::TaskSimulator;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn wide_tree(fallbacks: usize, library: &NodeLibrary) -> BehaviorTree {
    let one = r#"f( grasped "red cube"? idle! ) "#;
    let text = format!("s( {})", one.repeat(fallbacks));
    import(&text, library, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree
}

fn tree_size(c: &mut Criterion) {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let mut group = c.benchmark_group("tree_size");
    group.sample_size(10);
    for fallbacks in [1_000, 4_000, 8_000, 16_000, 32_000] {
        let tree = wide_tree(fallbacks, sim.library());
        group.throughput(Throughput::Elements(tree.size() as u64));
        group.bench_with_input(BenchmarkId::new("episode", fallbacks), &tree, |b, t| {
            b.iter(|| {
                let mut scorer = sim.scorer(None);
                black_box(sim.episode(t, &mut scorer).unwrap())
            })
        });
        group.bench_with_input(BenchmarkId::new("executor", fallbacks), &tree, |b, t| {
            b.iter(|| black_box(Executor::new(t, sim.library()).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, tree_size);
criterion_main!(benches);
