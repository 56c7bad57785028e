"""Assistant sessions from Python: goals, Send, the structure switch, the best tree, events
as objects with the protocol's field names, and an ask-and-tell optimiser of your own."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, Iterator, List, Optional, Tuple, Union

import numpy as np

from ._betr import Role, Score, Tree
from ._betr import Session as _NativeSession
from .task import Variable

TreeLike = Union[Tree, str]


class Event:
    """A session event: ``kind`` ("goals_translated", "planned", "improved", "evaluated",
    "feedback_applied", "warning", "error", "finished") and the protocol's fields as
    attributes (``event.run``, ``event.score``, ...); a field holding a tree is a
    :class:`Tree`."""

    __slots__ = ("kind", "_fields")

    def __init__(self, kind: str, fields: Dict[str, Any]) -> None:
        self.kind = kind
        self._fields = fields

    def __getattr__(self, name: str) -> Any:
        try:
            return self._fields[name]
        except KeyError:
            raise AttributeError(f"a {self.kind} event has no field {name!r}") from None

    def fields(self) -> Dict[str, Any]:
        """Every field by name."""
        return dict(self._fields)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Event) and (self.kind, self._fields) == (other.kind, other._fields)

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={v!r}" for k, v in self._fields.items() if k not in ("tree", "text"))
        name = "".join(part.capitalize() for part in self.kind.split("_"))
        return f"{name}({shown})"


@dataclass(frozen=True)
class Translation:
    """What the session understood of a goal text."""

    run: int
    translator: str
    goals: List[str]
    """The goal conditions, each in the string form."""
    rejected: List[Dict[str, Any]]
    unparsed: List[Dict[str, Any]]
    """Parts of the text not understood, with the reasons: words to rephrase."""
    ambiguous: List[Dict[str, Any]]
    """Words read one way of several: ``line``, the reading taken (``chosen``) and the
    ``alternatives``."""


class _AskTell:
    """Speaks the native session's list-based protocol to the user's optimiser, which gets
    numpy arrays: ``start(seed, x0, variables)`` (optional), ``ask(n)`` returning at most
    ``n`` candidates (parameter vectors, Trees or string forms; ``batch_size`` at a time,
    1 by default) and ``tell(results)`` with (candidate, Score) pairs."""

    def __init__(self, user: Any) -> None:
        for needed in ("ask", "tell"):
            if not callable(getattr(user, needed, None)):
                raise TypeError(f"an optimiser needs a method {needed}(...); {user!r} has none")
        self.user = user
        self.asked: List[Any] = []

    def start(self, seed: Tree, x0: List[float], rows: List[tuple]) -> None:
        self.asked = []
        start = getattr(self.user, "start", None)
        if callable(start):
            start(seed, np.asarray(x0, dtype=np.float64), [Variable(*r) for r in rows])

    def ask(self, n: int) -> List[Any]:
        size = min(n, int(getattr(self.user, "batch_size", 1)))
        asked = list(self.user.ask(size))
        self.asked = asked
        return [a.tolist() if isinstance(a, np.ndarray) else a for a in asked]

    def tell(self, scores: List[Score]) -> None:
        self.user.tell(list(zip(self.asked, scores)))


class Session:
    """An assistant session on a task (a shipped name or a scene file).

    ``config`` is a dict (the JSON config's fields, e.g. ``{"settings": {"seed": 3,
    "budget": {"evaluations": 300}}}``) or the path of a .json/.toml config file. With
    ``optimiser`` (an object with ``ask``/``tell``), it runs in ``role`` where GP
    (``Role.STRUCTURE``) or BO (``Role.PARAMETERS``) would, called from the session's worker
    with the GIL taken only around each call; an exception it raises ends the run with an
    ``error`` event and the session goes on. Use it as a context manager, or call
    :meth:`close`.
    """

    def __init__(
        self,
        task: str,
        config: Union[None, Dict[str, Any], str, "os.PathLike[str]"] = None,
        optimiser: Any = None,
        role: Role = Role.BOTH,
        name: str = "python",
    ) -> None:
        config_json = json.dumps(config) if isinstance(config, dict) else None
        config_path = os.fspath(config) if config is not None and config_json is None else None
        adapter = _AskTell(optimiser) if optimiser is not None else None
        self._native = _NativeSession(task, config_json, config_path, adapter, role, name)
        self._library = self._native.library

    def _event(self, text: str) -> Event:
        data = json.loads(text)
        kind = data.pop("event")
        if isinstance(data.get("tree"), dict):
            data["tree"] = Tree.parse(json.dumps(data["tree"]), "json", self._library)
        return Event(kind, data)

    def set_goals_text(self, text: str) -> Translation:
        """Goals as a person types them; the run planning and optimising them starts."""
        return Translation(**json.loads(self._native.set_goals_text_json(text)))

    def set_goals(self, goals: TreeLike) -> int:
        """Goals as a tree of conditions; returns the run's id."""
        return self._native.set_goals(goals)

    def send(self, tree: TreeLike) -> int:
        """The user's tree, planned and optimised toward the goals; returns the run's id."""
        return self._native.send(tree)

    def allow_structure_changes(self, allow: bool) -> int:
        """The structure switch (off: parameters only); returns the new run's id."""
        return self._native.allow_structure_changes(allow)

    def best(self) -> Optional[Tuple[Tree, Score]]:
        """The session's best tree so far and its score against the user's goals."""
        return self._native.best()

    def simulate(self, tree: TreeLike) -> Score:
        """One episode of ``tree`` scored against the user's goals."""
        return self._native.simulate(tree)

    def next_event(self, timeout: float = 60.0) -> Optional[Event]:
        """The next event, or None when none comes within ``timeout`` seconds."""
        text = self._native.next_event_json(timeout)
        return None if text is None else self._event(text)

    def events(self, timeout: float = 60.0) -> Iterator[Event]:
        """Events as they come, until none comes within ``timeout`` seconds."""
        while (event := self.next_event(timeout)) is not None:
            yield event

    def wait(self, run: int, timeout: float = 600.0) -> List[Event]:
        """The events up to and with run ``run``'s ``finished`` (fewer if one does not come
        within ``timeout`` seconds)."""
        out: List[Event] = []
        for event in self.events(timeout):
            out.append(event)
            if event.kind == "finished" and event.run == run:
                break
        return out

    def cancel(self) -> None:
        """Stops the running run (its ``finished`` says ``cancelled``)."""
        self._native.cancel()

    def close(self) -> List[Event]:
        """Ends the session; its remaining events."""
        return [self._event(t) for t in self._native.close()]

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
