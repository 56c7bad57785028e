"""Tasks from Python: episodes scored, batches, replays and the parameter vector."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Iterable, List, Optional, Sequence, Union

import numpy as np

from ._betr import Library, Score, Tree
from ._betr import Task as _NativeTask

TreeLike = Union[Tree, str]



@dataclass(frozen=True)
class Variable:
    """One optimisable parameter component of a tree, scaled to [0, 1] by its bounds."""

    node: int
    param: str
    component: int
    lower: float
    upper: float
    grid: float
    """The step of a coarse grid (e.g. quarter-turn angles), 0.0 when continuous."""


@dataclass(frozen=True)
class NodeStatus:
    """A node's status in a tick: "success", "failure" or "running"."""

    node: int
    status: str


@dataclass(frozen=True)
class FrameFailure:
    """An action that failed in a tick, with the world's message."""

    node: int
    action: str
    message: str


@dataclass(frozen=True)
class ObjectPose:
    """An object's centre (metres, world frame) and yaw (radians)."""

    name: str
    position: tuple
    yaw: float


@dataclass(frozen=True)
class Frame:
    """The state after one tick of an episode (the protocol's replay frame)."""

    tick: int
    root: Optional[str]
    statuses: List[NodeStatus]
    running: Optional[int]
    running_action: Optional[str]
    failures: List[FrameFailure]
    held: Optional[str]
    base: tuple
    """The robot's base: (x, y, yaw)."""
    objects: List[ObjectPose]

    @staticmethod
    def _from_json(d: dict) -> "Frame":
        base = d["base"]
        return Frame(
            tick=d["tick"],
            root=d["root"],
            statuses=[NodeStatus(**s) for s in d["statuses"]],
            running=d["running"],
            running_action=d["running_action"],
            failures=[FrameFailure(**f) for f in d["failures"]],
            held=d["held"],
            base=(base["x"], base["y"], base["yaw"]),
            objects=[
                ObjectPose(o["name"], tuple(o["position"]), o["yaw"]) for o in d["objects"]
            ],
        )


class Task:
    """One of the study's tasks ("cubes_and_bowl", "tableware", "trashpicking", ...) or a
    scene file: its physics world, its goals and its scorer.

    Raises :class:`TaskError` for a name that is no task and a file that is no scene.
    """

    def __init__(self, name_or_path: str) -> None:
        self._native = _NativeTask(name_or_path)

    @property
    def name(self) -> str:
        """The task's name."""
        return self._native.name

    @property
    def goal_text(self) -> str:
        """The task's goals as the study told them to people."""
        return self._native.goal_text

    @property
    def library(self) -> Library:
        """The task's node library (what its robot can do)."""
        return self._native.library

    def parse(self, text: str, format: str = "string") -> Tree:
        """Reads a tree ("string", "xml" or "json") against the task's library."""
        return self._native.parse(text, format)

    def simulate(self, tree: TreeLike) -> Score:
        """One episode of ``tree``, scored (the figures ``simulate --json`` prints)."""
        return self._native.simulate(tree)

    def simulate_batch(
        self, trees: Iterable[TreeLike], threads: Optional[int] = None
    ) -> List[Score]:
        """One episode of each tree on ``threads`` threads (all cores by default), the GIL
        released; the scores in input order, each equal to :meth:`simulate`'s. Ctrl-C ends
        it with KeyboardInterrupt."""
        return self._native.simulate_batch(list(trees), threads)

    def replay(self, tree: TreeLike, every: int = 1) -> List[Frame]:
        """The episode tick by tick: every ``every``-th tick and always the last."""
        data: Any = json.loads(self._native.replay_json(tree, every))
        return [Frame._from_json(f) for f in data["frames"]]

    def variables(self, tree: TreeLike) -> List[Variable]:
        """The tree's optimisable parameter components (neither locked nor goal
        conditions), in tree order."""
        return [Variable(*v) for v in self._native.variables(tree)]

    def encode(self, tree: TreeLike) -> np.ndarray:
        """The tree's parameter vector, each component scaled to [0, 1]."""
        return np.asarray(self._native.encode(tree), dtype=np.float64)

    def decode(
        self,
        tree: TreeLike,
        x: Sequence[float],
        decimals: Optional[int] = 2,
        snap: bool = True,
    ) -> Tree:
        """``tree`` with the parameter vector ``x`` put back: moved values rounded to
        ``decimals`` and, with ``snap``, put on coarse grids (as BO does); values that did
        not move are kept exactly. Raises ValueError for a wrong length or a NaN."""
        values = np.asarray(x, dtype=np.float64).ravel().tolist()
        return self._native.decode(tree, values, decimals, snap)

    def __repr__(self) -> str:
        return f"Task({self.name!r})"
