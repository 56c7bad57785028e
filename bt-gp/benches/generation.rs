//! One GP generation of 32 from each study task's reference solution, on 2 threads, with
//! children resumed from their parents' recordings (the default) and with whole episodes.
//!
//! `cargo bench -p bt-gp --bench generation`

#![allow(clippy::unwrap_used, reason = "benchmarks abort on setup errors")]
use bt_core::prelude::*;
use bt_gp::{Gp, GpParams, leaves_for};
use bt_sim::TaskSimulator;
use criterion::{Criterion, criterion_group, criterion_main};

fn generation(c: &mut Criterion) {
    for task in ["cubes_and_bowl", "tableware", "trashpicking"] {
        one_task(c, task);
    }
}

fn one_task(c: &mut Criterion, task: &str) {
    let sim = TaskSimulator::load(task).unwrap();
    let path = format!(
        "{}/../bt-sim/tasks/solutions/{task}.bt",
        env!("CARGO_MANIFEST_DIR")
    );
    let seed = import(
        &std::fs::read_to_string(path).unwrap(),
        sim.library(),
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let lib = NodeLibrary::study();
    for (resume, name) in [(true, ""), (false, "_whole_episodes")] {
        c.bench_function(&format!("gp/generation_32_{task}_2threads{name}"), |b| {
            b.iter_batched(
                || {
                    // A fresh run after its first generation, so each measured step is one
                    // generation of 32 new children (the fitness cache starts empty for
                    // them), resuming from the first generation's recordings.
                    let params = GpParams::study()
                        .seed(1)
                        .threads(2)
                        .resume(resume)
                        .check()
                        .unwrap();
                    let mut gp = Gp::new(
                        params,
                        lib.clone(),
                        &sim,
                        || sim.scorer(None),
                        leaves_for(&lib, &seed),
                    );
                    gp.init(&seed).unwrap();
                    gp.step().unwrap();
                    gp
                },
                |mut gp| gp.step().unwrap(),
                criterion::BatchSize::LargeInput,
            )
        });
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(20); targets = generation }
criterion_main!(benches);
