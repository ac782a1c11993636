"""SERKET-style message passing between modules (Nakamura et al. 2018).

A :class:`Module` owns its latent variables and exposes named input and output ports. A
:class:`Graph` joins an output port to input ports by named edges; each edge carries a typed
:class:`Message`. A schedule lists which modules update, in which order, for how many rounds
(the paper's Algorithm 1 is one schedule). An entry of the schedule may be a tuple of module
names: those modules only read messages sent before the tuple and update concurrently in threads
(the three lower MLDAs of Algorithm 1 are independent given the top's message, and the Gibbs
kernels release the GIL), their messages delivered afterwards in the tuple's order, so the result
does not depend on thread timing. Modules never call each other: a module sees only the
messages on its input edges, so any module can be replaced by another with the same ports.

The graph is validated before it runs (unknown modules or ports, kinds that do not match, required
inputs without an edge) and every message is checked against its port's declared shape when it is
sent, so a wiring mistake fails with an error that names the edge, not deep inside a sampler. A
wiring mistake is the caller's (an :class:`~cogarch.errors.InputError`); a message that does
not fit its port (wrong shape, NaN, negative counts), a module that sends on a port it does not
have, or an input still without a message when its module updates is a fault of the modules'
own code, which the input checks at the entry points should have made impossible: an
:class:`~cogarch.errors.InternalError`, with its traceback.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from enum import StrEnum
from functools import lru_cache

import numpy as np

from cogarch.errors import InputError, InternalError


class Phase(StrEnum):
    """What a graph run does: learn new documents (Algorithm 1) or recognise (Appendix B)."""

    LEARN = "learn"
    RECOGNIZE = "recognize"


#: The message kinds a port may declare.
KINDS = frozenset({"categorical", "counts", "weights"})


@dataclass(frozen=True)
class Port:
    """A named input or output of a module.

    ``shape`` gives the expected array shape; ``None`` in a position means "any size" (e.g. the
    number of documents). ``required`` inputs must have an edge before the graph may run; an
    optional input that has not yet received a message is simply absent from the inbox (e.g. the
    top-down prior of Eq. 10 before the first top update).
    """

    name: str
    kind: str
    shape: tuple[int | None, ...]
    required: bool = True

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError(
                f"port {self.name!r}: unknown kind {self.kind!r}; use one of {sorted(KINDS)}"
            )

    def check_shape(self, data: np.ndarray, where: str) -> None:
        """An :class:`InternalError` if a message ``data`` does not have this port's shape."""
        if data.ndim != len(self.shape) or any(
            want is not None and want != got
            for want, got in zip(self.shape, data.shape, strict=True)
        ):
            raise InternalError(
                f"{where}: shape {data.shape} does not match port shape {self.shape}"
            )

    def check(self, data: np.ndarray, where: str) -> None:
        """An :class:`InternalError` if a message ``data`` does not fit this port's shape or
        kind."""
        self.check_shape(data, where)
        if not np.all(np.isfinite(data)):
            raise InternalError(f"{where}: message contains NaN or infinite values")
        if self.kind != "weights" and np.any(data < 0):
            raise InternalError(f"{where}: {self.kind} message has negative entries")


@dataclass(frozen=True)
class Message:
    """What travels along an edge: its name, kind, array, source and target ``module.port``."""

    name: str
    kind: str
    data: np.ndarray
    source: str
    target: str


class Module(ABC):
    """A probabilistic module with named ports.

    Subclasses set ``name``, ``inputs`` and ``outputs`` and implement :meth:`update`, which reads
    the messages that have arrived (keyed by input port name) and returns the arrays to send,
    keyed by output port name.
    """

    name: str
    inputs: Mapping[str, Port]
    outputs: Mapping[str, Port]

    @abstractmethod
    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        """Update the module's latent variables from ``inbox``; return its outgoing messages."""


@lru_cache(maxsize=4)
def _executor(max_workers: int) -> ThreadPoolExecutor:
    """A thread pool kept for the life of the process (starting threads per round costs ms)."""
    return ThreadPoolExecutor(max_workers, thread_name_prefix="cogarch-graph")


@dataclass(frozen=True)
class Edge:
    """A named edge from ``source`` (``module.port``) to ``target`` (``module.port``)."""

    name: str
    source: str
    target: str


def _split(endpoint: str) -> tuple[str, str]:
    module, sep, port = endpoint.partition(".")
    if not sep or not module or not port:
        raise InputError(f"endpoint {endpoint!r} must be written 'module.port'")
    return module, port


@dataclass
class Graph:
    """Modules joined by named edges, run by a schedule.

    >>> g = Graph()                                          # doctest: +SKIP
    >>> g.add(lower_o); g.add(top)                           # doctest: +SKIP
    >>> g.connect("P1O", "object.posterior", "top.object")   # doctest: +SKIP
    >>> g.run(["object", "top"], rounds=5)                   # doctest: +SKIP
    """

    max_workers: int = 1
    modules: dict[str, Module] = field(default_factory=dict)
    edges: dict[str, Edge] = field(default_factory=dict)
    _mailbox: dict[str, Message] = field(default_factory=dict, repr=False)

    def add(self, module: Module) -> None:
        """Add a module; its name must be new."""
        if module.name in self.modules:
            raise InputError(f"a module named {module.name!r} is already in the graph")
        self.modules[module.name] = module

    def connect(self, name: str, source: str, target: str) -> None:
        """Join output port ``source`` to input port ``target`` by an edge called ``name``."""
        if name in self.edges:
            raise InputError(f"an edge named {name!r} is already in the graph")
        if any(edge.target == target for edge in self.edges.values()):
            raise InputError(f"input {target!r} already has an edge")
        self.edges[name] = Edge(name, source, target)

    def _port(self, endpoint: str, side: str) -> Port:
        module_name, port_name = _split(endpoint)
        if module_name not in self.modules:
            raise InputError(f"unknown module {module_name!r} in {endpoint!r}")
        ports = getattr(self.modules[module_name], side)
        if port_name not in ports:
            raise InputError(
                f"module {module_name!r} has no {side[:-1]} port {port_name!r}; "
                f"it has {sorted(ports)}"
            )
        return ports[port_name]

    def validate(self, schedule: Sequence[str | tuple[str, ...]]) -> None:
        """Check the wiring and the schedule; an InputError names the first problem."""
        for edge in self.edges.values():
            out, inp = self._port(edge.source, "outputs"), self._port(edge.target, "inputs")
            if out.kind != inp.kind:
                raise InputError(
                    f"edge {edge.name!r}: {edge.source} sends {out.kind!r} "
                    f"but {edge.target} expects {inp.kind!r}"
                )
            if len(out.shape) != len(inp.shape) or any(
                a is not None and b is not None and a != b
                for a, b in zip(out.shape, inp.shape, strict=True)
            ):
                raise InputError(
                    f"edge {edge.name!r}: shape {out.shape} of {edge.source} does not match "
                    f"shape {inp.shape} of {edge.target}"
                )
        wired = {edge.target for edge in self.edges.values()}
        for module in self.modules.values():
            for port in module.inputs.values():
                endpoint = f"{module.name}.{port.name}"
                if port.required and endpoint not in wired:
                    raise InputError(f"required input {endpoint!r} has no edge")
        for entry in schedule:
            names = (entry,) if isinstance(entry, str) else tuple(entry)
            for name in names:
                if name not in self.modules:
                    raise InputError(f"schedule names unknown module {name!r}")
                if names.count(name) > 1:
                    # Two threads would update the same latent variables at once.
                    raise InputError(f"module {name!r} appears twice in one schedule entry")

    def run(self, schedule: Sequence[str | tuple[str, ...]], rounds: int = 1) -> None:
        """Validate, then update the modules in ``schedule`` order, ``rounds`` times.

        After each module update its outputs are sent along every edge leaving it; the target
        module reads the newest message on each of its inputs when it next updates.
        """
        if rounds < 1:
            raise InputError(f"rounds must be >= 1, got {rounds}")
        self.validate(schedule)
        for _ in range(rounds):
            for entry in schedule:
                if isinstance(entry, str):
                    self.step(entry)
                else:
                    self.step_together(entry)

    def step(self, name: str) -> None:
        """Update one module from its inbox and deliver what it sends."""
        self._deliver(name, self.modules[name].update(self._inbox(name)))

    def step_together(self, names: Sequence[str]) -> None:
        """Update ``names`` concurrently from the current messages, then deliver in order."""
        inboxes = [self._inbox(name) for name in names]
        if self.max_workers <= 1 or len(names) == 1:
            sent = [self.modules[n].update(box) for n, box in zip(names, inboxes, strict=True)]
        else:
            pool = _executor(self.max_workers)
            futures = [
                pool.submit(self.modules[n].update, box)
                for n, box in zip(names, inboxes, strict=True)
            ]
            sent = [future.result() for future in futures]
        for name, out in zip(names, sent, strict=True):
            self._deliver(name, out)

    def _inbox(self, name: str) -> dict[str, Message]:
        module = self.modules[name]
        inbox = {
            _split(edge.target)[1]: self._mailbox[edge.name]
            for edge in self.edges.values()
            if _split(edge.target)[0] == name and edge.name in self._mailbox
        }
        missing = [p.name for p in module.inputs.values() if p.required and p.name not in inbox]
        if missing:
            raise InternalError(f"module {name!r} cannot update: no message yet on {missing}")
        return inbox

    def _deliver(self, name: str, sent: Mapping[str, np.ndarray]) -> None:
        module = self.modules[name]
        unknown = set(sent) - set(module.outputs)
        if unknown:
            raise InternalError(f"module {name!r} sent on unknown output ports {sorted(unknown)}")
        for edge in self.edges.values():
            src_module, src_port = _split(edge.source)
            if src_module != name or src_port not in sent:
                continue
            port = module.outputs[src_port]
            data = np.asarray(sent[src_port])
            port.check(data, f"edge {edge.name!r} ({edge.source} -> {edge.target})")
            # Validation made both ends' kinds agree: the values need checking only once.
            target = self._port(edge.target, "inputs")
            target.check_shape(data, f"edge {edge.name!r} at {edge.target}")
            self._mailbox[edge.name] = Message(edge.name, port.kind, data, edge.source, edge.target)

    def message(self, edge: str) -> Message:
        """The newest message sent along ``edge``."""
        if edge not in self._mailbox:
            raise KeyError(f"no message has been sent along edge {edge!r}")
        return self._mailbox[edge]

    def clear(self) -> None:
        """Forget every message in transit (e.g. between two independent runs)."""
        self._mailbox.clear()
