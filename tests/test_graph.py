"""Tests of the message-passing graph (``cogarch.graph``; paper §3.4, Algorithm 1)."""

from __future__ import annotations

import threading
from collections.abc import Mapping

import numpy as np
import pytest

from cogarch.errors import CogarchError, InputError, InternalError
from cogarch.graph import Graph, Message, Module, Port


class Source(Module):
    """Sends ``value`` (counts, shape (n, 2)): its round number, or a fixed array if given."""

    def __init__(self, name: str = "src", shape: tuple[int | None, ...] = (None, 2), send=None):
        self.name = name
        self.inputs = {}
        self.outputs = {"value": Port("value", "counts", shape)}
        self.send = send
        self.calls = 0

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        self.calls += 1
        if self.send is not None:
            return {"value": self.send}
        return {"value": np.full((3, 2), float(self.calls))}


class Sink(Module):
    """Records every inbox it sees."""

    def __init__(
        self,
        name: str = "dst",
        kind: str = "counts",
        shape: tuple[int | None, ...] = (None, 2),
        required: bool = True,
    ):
        self.name = name
        self.inputs = {"value": Port("value", kind, shape, required=required)}
        self.outputs = {}
        self.seen: list[dict[str, Message]] = []

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        self.seen.append(dict(inbox))
        return {}


def wired(source: Module | None = None, sink: Module | None = None) -> Graph:
    graph = Graph()
    graph.add(source or Source())
    graph.add(sink or Sink())
    graph.connect("e", "src.value", "dst.value")
    return graph


# ---------------------------------------------------------------------- validation
def test_valid_graph_validates() -> None:
    wired().validate(["src", "dst"])


def test_missing_required_input() -> None:
    graph = Graph()
    graph.add(Source())
    graph.add(Sink())
    with pytest.raises(ValueError, match=r"required input 'dst.value' has no edge"):
        graph.validate(["src", "dst"])


def test_optional_input_may_stay_unwired() -> None:
    graph = Graph()
    graph.add(Sink(required=False))
    graph.run(["dst"])
    assert graph.modules["dst"].seen == [{}]


def test_kind_mismatch() -> None:
    graph = wired(sink=Sink(kind="categorical"))
    with pytest.raises(ValueError, match=r"edge 'e'.*'counts'.*'categorical'"):
        graph.validate(["src", "dst"])


@pytest.mark.parametrize("shape", [(None, 3), (None, 2, 1), (4, 5)])
def test_shape_mismatch(shape: tuple[int | None, ...]) -> None:
    graph = wired(sink=Sink(shape=shape))
    with pytest.raises(ValueError, match=r"edge 'e': shape .* does not match"):
        graph.validate(["src", "dst"])


def test_free_dimension_matches_fixed_one() -> None:
    wired(source=Source(shape=(3, 2)), sink=Sink(shape=(None, 2))).validate(["src", "dst"])


@pytest.mark.parametrize(
    ("source", "target", "match"),
    [
        ("src.nope", "dst.value", r"module 'src' has no output port 'nope'; it has \['value'\]"),
        ("src.value", "dst.nope", r"module 'dst' has no input port 'nope'"),
        ("ghost.value", "dst.value", r"unknown module 'ghost' in 'ghost.value'"),
        ("src.value", "ghost.value", r"unknown module 'ghost'"),
        ("srcvalue", "dst.value", r"must be written 'module.port'"),
    ],
)
def test_unknown_endpoint(source: str, target: str, match: str) -> None:
    graph = Graph()
    graph.add(Source())
    graph.add(Sink(required=False))
    graph.connect("e", source, target)
    with pytest.raises(ValueError, match=match):
        graph.validate(["src"])


def test_unknown_module_in_schedule() -> None:
    with pytest.raises(ValueError, match=r"schedule names unknown module 'top'"):
        wired().run(["src", "top"])


def test_unknown_module_in_schedule_fails_before_any_update() -> None:
    graph = wired()
    with pytest.raises(ValueError):
        graph.run(["src", "dst", "top"])
    assert graph.modules["src"].calls == 0


def test_duplicate_edge_name() -> None:
    graph = wired(sink=Sink(required=False))
    graph.add(Sink("dst2"))
    with pytest.raises(ValueError, match=r"an edge named 'e' is already in the graph"):
        graph.connect("e", "src.value", "dst2.value")


def test_duplicate_edge_target() -> None:
    graph = wired()
    graph.add(Source("src2"))
    with pytest.raises(ValueError, match=r"input 'dst.value' already has an edge"):
        graph.connect("e2", "src2.value", "dst.value")


def test_one_output_may_feed_several_inputs() -> None:
    graph = wired()
    graph.add(Sink("dst2"))
    graph.connect("e2", "src.value", "dst2.value")
    graph.run(["src", "dst", "dst2"])
    assert graph.modules["dst2"].seen[0]["value"].data[0, 0] == 1.0


def test_duplicate_module() -> None:
    graph = Graph()
    graph.add(Source())
    with pytest.raises(ValueError, match=r"a module named 'src' is already in the graph"):
        graph.add(Source())


def test_unknown_port_kind() -> None:
    with pytest.raises(ValueError, match=r"port 'x': unknown kind 'probabilities'"):
        Port("x", "probabilities", (None,))


def test_rounds_must_be_positive() -> None:
    with pytest.raises(InputError, match=r"rounds must be >= 1"):
        wired().run(["src", "dst"], rounds=0)


# ---------------------------------------------------------------------- running
def test_required_input_without_message_yet() -> None:
    graph = wired()
    with pytest.raises(
        InternalError, match=r"module 'dst' cannot update: no message yet on \['value'\]"
    ):
        graph.run(["dst", "src"])


def test_message_delivery_order_same_round() -> None:
    graph = wired()
    graph.run(["src", "dst"], rounds=3)
    seen = graph.modules["dst"].seen
    assert [m["value"].data[0, 0] for m in seen] == [1.0, 2.0, 3.0]
    message = seen[0]["value"]
    assert (message.name, message.kind, message.source, message.target) == (
        "e",
        "counts",
        "src.value",
        "dst.value",
    )


def test_message_delivery_order_previous_round() -> None:
    graph = wired(sink=Sink(required=False))
    graph.run(["dst", "src"], rounds=3)
    seen = graph.modules["dst"].seen
    # The sink updates first: nothing in round 1, then the source's message of the round before.
    assert seen[0] == {}
    assert [m["value"].data[0, 0] for m in seen[1:]] == [1.0, 2.0]
    assert graph.message("e").data[0, 0] == 3.0


def test_newest_message_wins() -> None:
    graph = wired()
    graph.run(["src", "src", "src", "dst"])
    assert graph.modules["dst"].seen[-1]["value"].data[0, 0] == 3.0


def test_wrong_shape_at_run_time_names_the_edge() -> None:
    graph = wired(source=Source(send=np.ones((3, 5))))
    with pytest.raises(InternalError, match=r"edge 'e' \(src.value -> dst.value\): shape \(3, 5\)"):
        graph.run(["src", "dst"])
    assert graph.modules["dst"].seen == []


def test_message_checked_against_the_input_port_too() -> None:
    graph = wired(source=Source(shape=(None, 2)), sink=Sink(shape=(4, 2)))
    with pytest.raises(InternalError, match=r"edge 'e' at dst.value: shape \(3, 2\)"):
        graph.run(["src", "dst"])


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (np.array([[1.0, np.nan]]), r"edge 'e'.*NaN or infinite"),
        (np.array([[1.0, np.inf]]), r"edge 'e'.*NaN or infinite"),
        (np.array([[1.0, -1.0]]), r"edge 'e'.*counts message has negative entries"),
    ],
)
def test_bad_message_values(data: np.ndarray, match: str) -> None:
    """A message is made by a module's own code: one that does not fit its port is a bug."""
    with pytest.raises(InternalError, match=match) as info:
        wired(source=Source(send=data)).run(["src", "dst"])
    assert not isinstance(info.value, CogarchError)


def test_weights_may_be_negative() -> None:
    port = Port("w", "weights", (2,))
    port.check(np.array([-1.0, 2.0]), "here")
    with pytest.raises(InternalError, match="here: shape"):
        port.check(np.array([1.0]), "here")


def test_sending_on_unknown_port() -> None:
    class Rogue(Source):
        def update(self, inbox):
            return {"value": np.ones((1, 2)), "extra": np.ones(1)}

    with pytest.raises(
        InternalError, match=r"module 'src' sent on unknown output ports \['extra'\]"
    ):
        wired(source=Rogue()).run(["src", "dst"])


def test_message_lookup_and_clear() -> None:
    graph = wired()
    with pytest.raises(KeyError, match="no message has been sent along edge 'e'"):
        graph.message("e")
    graph.run(["src", "dst"])
    assert graph.message("e").data.shape == (3, 2)
    graph.clear()
    with pytest.raises(KeyError):
        graph.message("e")


# ---------------------------------------------------------------------- a two-module loop
class Accumulator(Module):
    """x ← a·(incoming y, 0 before any message) + b; sends x. Never calls the other module."""

    def __init__(self, name: str, a: float, b: float):
        self.name = name
        self.a, self.b = a, b
        self.inputs = {"y": Port("y", "weights", (1,), required=False)}
        self.outputs = {"x": Port("x", "weights", (1,))}
        self.history: list[float] = []

    def update(self, inbox: Mapping[str, Message]) -> Mapping[str, np.ndarray]:
        y = inbox["y"].data[0] if "y" in inbox else 0.0
        x = self.a * y + self.b
        self.history.append(float(x))
        return {"x": np.array([x])}


def test_two_module_loop_passes_messages_round_by_round() -> None:
    graph = Graph()
    first, second = Accumulator("first", 2.0, 1.0), Accumulator("second", -1.0, 3.0)
    graph.add(first)
    graph.add(second)
    graph.connect("up", "first.x", "second.y")
    graph.connect("down", "second.x", "first.y")
    graph.run(["first", "second"], rounds=4)
    x, y = [], []
    last_y = 0.0
    for _ in range(4):
        x.append(2.0 * last_y + 1.0)
        last_y = -1.0 * x[-1] + 3.0
        y.append(last_y)
    assert first.history == x
    assert second.history == y
    assert graph.message("down").data[0] == y[-1]
    assert graph.message("up").source == "first.x"


# ---------------------------------------------------------------------- concurrent entries
@pytest.mark.parametrize("workers", [1, 2])
def test_tuple_entry_reads_messages_sent_before_it(workers: int) -> None:
    """Modules of one schedule tuple see the messages from before the tuple, not each other's,
    with or without threads."""
    graph = Graph(max_workers=workers)
    first, second = Accumulator("first", 2.0, 1.0), Accumulator("second", -1.0, 3.0)
    graph.add(first)
    graph.add(second)
    graph.connect("up", "first.x", "second.y")
    graph.connect("down", "second.x", "first.y")
    graph.run([("first", "second")], rounds=3)
    # Jacobi iteration: both start from "no message" (y = 0), then read each other's last value.
    x, y = 0.0, 0.0
    xs, ys = [], []
    for r in range(3):
        x, y = 2.0 * (y if r else 0.0) + 1.0, -1.0 * (x if r else 0.0) + 3.0
        xs.append(x)
        ys.append(y)
    assert first.history == xs
    assert second.history == ys


def test_tuple_entry_runs_concurrently() -> None:
    """Two modules that each wait for the other can only finish if they run at the same time."""
    barrier = threading.Barrier(2, timeout=10)

    class Waiter(Source):
        def update(self, inbox):
            barrier.wait()
            return super().update(inbox)

    graph = Graph(max_workers=2)
    graph.add(Waiter("a"))
    graph.add(Waiter("b"))
    graph.add(Sink("dst"))
    graph.connect("e", "b.value", "dst.value")
    graph.run([("a", "b"), "dst"])
    assert graph.modules["dst"].seen[0]["value"].data[0, 0] == 1.0


def test_tuple_entry_sequential_with_one_worker() -> None:
    graph = Graph(max_workers=1)
    graph.add(Source("a"))
    graph.add(Sink("dst"))
    graph.connect("e", "a.value", "dst.value")
    graph.run([("a",), ("dst",)], rounds=2)
    assert [m["value"].data[0, 0] for m in graph.modules["dst"].seen] == [1.0, 2.0]


def test_tuple_entry_validation() -> None:
    graph = wired()
    with pytest.raises(ValueError, match=r"schedule names unknown module 'ghost'"):
        graph.run([("src", "ghost"), "dst"])
    with pytest.raises(ValueError, match=r"module 'src' appears twice in one schedule entry"):
        graph.run([("src", "src"), "dst"])
    assert graph.modules["src"].calls == 0


def test_tuple_entry_wrong_shape_names_the_edge() -> None:
    graph = Graph(max_workers=2)
    graph.add(Source("a"))
    graph.add(Source("src", send=np.ones((2, 7))))
    graph.add(Sink("dst"))
    graph.connect("e", "src.value", "dst.value")
    with pytest.raises(InternalError, match=r"edge 'e' \(src.value -> dst.value\): shape \(2, 7\)"):
        graph.run([("a", "src"), "dst"])
