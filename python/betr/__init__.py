"""betr from Python: behaviour trees for robots, the study's tasks at native speed.

Trees read and write BehaviorTree.CPP's XML, the study's string form and JSON
(:class:`Tree`); a :class:`Task` runs a tree's episode in the task's rigid-body physics
world and scores it as ``cargo run --example simulate -- --json`` does, one at a time or a
batch on every core with the GIL released; a tree's optimisable parameters come out and go
back as numpy arrays; a :class:`Session` runs the assistant on a task, with an
ask-and-tell optimiser of your own in GP's or BO's place if you give it one.

>>> import betr
>>> task = betr.Task("cubes_and_bowl")
>>> tree = task.parse('s( "green cube" in "bowl"? )')
>>> task.simulate(tree).success
False
"""

from __future__ import annotations

from ._betr import (
    BetrError,
    Library,
    Role,
    Score,
    SimulationError,
    TaskError,
    Tree,
    TreeError,
)
from .session import Event, Session, Translation
from .task import Frame, FrameFailure, NodeStatus, ObjectPose, Task, Variable

__all__ = [
    "BetrError",
    "Event",
    "Frame",
    "FrameFailure",
    "Library",
    "NodeStatus",
    "ObjectPose",
    "Role",
    "Score",
    "Session",
    "SimulationError",
    "Task",
    "TaskError",
    "Translation",
    "Tree",
    "TreeError",
    "Variable",
]
