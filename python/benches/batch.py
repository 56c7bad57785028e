"""The Python package's batch against the Rust batch: 256 episodes of cubes_and_bowl's
reference solution on 2 threads, timed 20 times; prints the median in milliseconds.
Compare with criterion's `episode/cubes_and_bowl/batch256_2threads`
(`cargo bench -p bt-sim --bench episode -- batch256`).

    python python/benches/batch.py
"""

import pathlib
import statistics
import time

import betr

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    task = betr.Task("cubes_and_bowl")
    tree = betr.Tree.load(str(ROOT / "bt-sim" / "tasks" / "solutions" / "cubes_and_bowl.bt"))
    trees = [tree] * 256
    task.simulate_batch(trees, threads=2)  # warm-up
    times = []
    for _ in range(20):
        start = time.perf_counter()
        task.simulate_batch(trees, threads=2)
        times.append(time.perf_counter() - start)
    print(f"simulate_batch, 256 cubes_and_bowl episodes on 2 threads: median {statistics.median(times) * 1e3:.1f} ms "
          f"(min {min(times) * 1e3:.1f}, max {max(times) * 1e3:.1f}, 20 runs)")


if __name__ == "__main__":
    main()
