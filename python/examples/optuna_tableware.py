"""Optuna's TPE sampler as a session's parameter optimiser on tableware, against betr's BO.

Both runs are NO_GP runs (the planner's tree, then parameters only), TPE in BO's place
in one of them, with the same seed and evaluation budget; the best score after each number of evaluations is printed as
a table (the README's curve).

    pip install ./python optuna==5.1.0
    python python/examples/optuna_tableware.py [--evaluations 150] [--seed 1]
"""

from __future__ import annotations

import argparse

import numpy as np
import optuna

import betr


class OptunaTPE:
    """Optuna's ask-and-tell interface over the tree's parameter vector (each in [0, 1])."""

    batch_size = 1

    def __init__(self, seed: int) -> None:
        self.seed = seed

    def start(self, seed_tree: betr.Tree, x0: np.ndarray, variables) -> None:
        sampler = optuna.samplers.TPESampler(seed=self.seed)
        self.study = optuna.create_study(direction="maximize", sampler=sampler)
        self.space = {
            f"x{i}": optuna.distributions.FloatDistribution(0.0, 1.0) for i in range(len(x0))
        }
        # The planned tree is the first trial, as it is BO's first point.
        self.study.enqueue_trial({f"x{i}": float(v) for i, v in enumerate(x0)})
        self.pending = []

    def ask(self, n: int):
        self.pending = [self.study.ask(self.space) for _ in range(n)]
        return [np.array([t.params[k] for k in self.space]) for t in self.pending]

    def tell(self, results) -> None:
        for trial, (_, score) in zip(self.pending, results):
            self.study.tell(trial, score.score)


def curve(optimiser, evaluations: int, seed: int) -> list:
    """(evaluations, best score) after each improvement of one parameters-only run."""
    config = {
        "settings": {
            "seed": seed,
            "variant": "NO_GP",
            "budget": {"evaluations": evaluations},
        }
    }
    kwargs = {} if optimiser is None else {"optimiser": optimiser, "role": betr.Role.PARAMETERS, "name": "tpe"}
    with betr.Session("tableware", config=config, **kwargs) as session:
        run = session.set_goals_text(betr.Task("tableware").goal_text).run
        events = session.wait(run, timeout=3600)
    return [(e.evaluations, e.score) for e in events if e.kind == "improved"]


def best_at(points: list, n: int) -> float:
    return max((s for e, s in points if e <= n), default=float("nan"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=150)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    tpe = curve(OptunaTPE(args.seed), args.evaluations, args.seed)
    bo = curve(None, args.evaluations, args.seed)
    marks = [n for n in (1, 10, 25, 50, 100, 150, 300, 600) if n <= args.evaluations]
    print("evaluations  TPE (Optuna)  BO (betr)")
    for n in marks:
        print(f"{n:11d}  {best_at(tpe, n):12.2f}  {best_at(bo, n):9.2f}")


if __name__ == "__main__":
    main()
