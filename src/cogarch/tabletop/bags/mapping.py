"""The mapping file (TOML): how a robot's ROS bags become the rows of a dataset directory.

A mapping says how the recording is cut into observations (``[cut]``), where the episodes
begin (``[episodes]``), which topic feeds which modality through which sensor
(``[modalities.NAME]``), where the utterances come from (``[speech]``), which topics hold the
labels (``[labels]``) and, optionally, a topic holding the robot's agent configuration
(``agent``). Every key is checked when the file is read: an unknown key, a missing one or a
value of the wrong kind is a :class:`MappingError` naming the file and the key.
examples/bags/README.md documents every key with the mapping of the simulated robot and one
for a typical real set-up.

The sensors are the simulated robot's (:mod:`cogarch.tabletop.world`), called on the recorded
messages:

- ``joints``: ``sensor_msgs/JointState`` → the joint-trajectory histogram of the arm's motion
  sensing (:func:`cogarch.tabletop.world.sensors.joint_histogram`), for the joints named, in
  the mapping's order;
- ``camera``: ``sensor_msgs/Image`` (and a depth image) → tabletop segmentation
  (:class:`~cogarch.tabletop.world.perception.TabletopSegmenter`) and the visual features of
  the object acted on (:class:`~cogarch.tabletop.world.features.BovwColourExtractor`, its
  codebook learnt on the bags' own images);
- ``reward``: a numeric topic → the one-hot of the reward's sign (negative, zero, positive), as
  the simulated robot's reward sensor;
- ``array``: any other numeric topic (a number or a ``*MultiArray``) → the modality as it is.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cogarch.errors import DataError
from cogarch.tabletop.world.arm import CONFIGURATION_RANGE, Execution

__all__ = [
    "BagError",
    "CameraSource",
    "Cut",
    "Episodes",
    "JointSource",
    "BagMapping",
    "MappingError",
    "CommandSource",
    "NumericSource",
    "Source",
    "Speech",
    "read_mapping",
]

CUTS = ("message", "events", "fixed")
SELECTIONS = ("target", "largest", "centre")


class MappingError(DataError):
    """A mapping file that cannot be used (the message names the file and the key)."""


class BagError(DataError):
    """A recording that does not fit its mapping (the message names the bag, topic and time)."""


@dataclass(frozen=True)
class Cut:
    """How the recording becomes observations: ``message``, one per message of ``topic`` (from
    it to the next); ``events``, one per window from a message of ``start`` to the next message
    of ``end``; ``fixed``, windows of ``period`` seconds from the bag's start."""

    by: str
    topic: str | None = None
    start: str | None = None
    end: str | None = None
    period: float | None = None

    def topics(self) -> tuple[str, ...]:
        return tuple(t for t in (self.topic, self.start, self.end) if t is not None)


@dataclass(frozen=True)
class Episodes:
    """``bag``: one episode per bag; ``topic``: a new episode at every message of ``topic``."""

    by: str = "bag"
    topic: str | None = None


@dataclass(frozen=True)
class JointSource:
    """The ``joints`` sensor: the positions of ``joints`` in the JointState messages of
    ``topic`` within a window, as the arm's encoders record them (``low`` / ``high``: each
    entry's range, ``speed``: its nominal speed; ``rate``: samples per second, by default the
    median interval of the window's messages). ``required = false``: a window without two joint
    states is a step without motion, a row of zeros (the simulated arm records only while it
    moves)."""

    topic: str
    joints: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    speed: tuple[float, ...]
    angle_bins: int = 12
    counts: int = 160
    rate: float | None = None
    required: bool = True

    sensor = "joints"

    def topics(self) -> tuple[str, ...]:
        return (self.topic,)


@dataclass(frozen=True)
class CameraSource:
    """The ``camera`` sensor: colour ``image`` and optional ``depth`` topics, the object acted
    on chosen by ``select``: ``target``, the candidate whose box overlaps the latest
    RegionOfInterest of ``target`` most (intersection over union at least 0.5), in the latest
    image before it (the object stays the one acted on until the next target: a held toy);
    ``largest`` or ``centre``, the largest candidate or the one nearest the image centre, in
    the window's latest image. ``camera``: CameraConfig fields (``fov``,
    ``far``...; the image size comes from the images), ``segmenter``: SegmenterConfig fields,
    ``features``: BovwColourExtractor arguments, ``seed``: the codebook's k-means seed,
    ``sync``: the largest gap (s) between an image and its depth image."""

    image: str
    depth: str | None = None
    target: str | None = None
    select: str = "target"
    camera: Mapping[str, Any] = field(default_factory=dict)
    segmenter: Mapping[str, Any] = field(default_factory=dict)
    features: Mapping[str, Any] = field(default_factory=dict)
    seed: int = 0
    sync: float = 0.05
    required: bool = True

    sensor = "camera"

    def topics(self) -> tuple[str, ...]:
        return tuple(t for t in (self.image, self.depth, self.target) if t is not None)


@dataclass(frozen=True)
class NumericSource:
    """The ``reward`` sensor (the one-hot of the sign of the window's summed rewards; none is
    a reward of 0 when not ``required``) or the ``array`` one (the window's last message as
    the row; none is a row of zeros when not ``required``)."""

    sensor: str
    topic: str
    required: bool = True

    def topics(self) -> tuple[str, ...]:
        return (self.topic,)


@dataclass(frozen=True)
class CommandSource:
    """The ``command`` sensor: the one-hot, over ``labels``, of the window's last message of a
    ``std_msgs/String`` topic naming the motor program the robot ran (an efference copy, as the
    simulated robot's ``motion_onehot``; docs/world.md, "The motion sensed"). No message is a
    row of zeros when not ``required``."""

    topic: str
    labels: tuple[str, ...]
    required: bool = True

    def topics(self) -> tuple[str, ...]:
        return (self.topic,)


Source = JointSource | CameraSource | NumericSource | CommandSource


@dataclass(frozen=True)
class Speech:
    """Utterances: every String message of ``topic`` in a window, as the words of
    ``tokenizer`` (a registered tokenizer, :mod:`cogarch.language.tokenize`)."""

    topic: str
    tokenizer: str = "unicode"


@dataclass(frozen=True)
class BagMapping:
    """A whole mapping file (see the module docstring)."""

    cut: Cut
    episodes: Episodes
    modalities: dict[str, Source]
    speech: Speech | None = None
    labels: dict[str, str] = field(default_factory=dict)
    agent: str | None = None

    def topics(self) -> tuple[str, ...]:
        """Every topic the mapping reads, each once."""
        named = [*self.cut.topics()]
        if self.episodes.topic is not None:
            named.append(self.episodes.topic)
        for source in self.modalities.values():
            named.extend(source.topics())
        if self.speech is not None:
            named.append(self.speech.topic)
        named.extend(self.labels.values())
        if self.agent is not None:
            named.append(self.agent)
        return tuple(dict.fromkeys(named))


class _Table:
    """One table of the file, its keys taken one by one and checked."""

    def __init__(self, data: Any, where: str, file: str) -> None:
        if not isinstance(data, dict):
            raise MappingError(f"{file}: {where} must be a table")
        self.data, self.where, self.file, self.used = data, where, file, set()

    def _fail(self, key: str, need: str) -> MappingError:
        return MappingError(f"{self.file}: {self.where}.{key} must be {need}")

    def get(self, key: str, kind: type | tuple[type, ...], need: str, default: Any = None) -> Any:
        self.used.add(key)
        if key not in self.data:
            return default
        value = self.data[key]
        if isinstance(value, bool) and bool not in (kind if isinstance(kind, tuple) else (kind,)):
            raise self._fail(key, need)
        if not isinstance(value, kind):
            raise self._fail(key, need)
        return value

    def required(self, key: str, kind: type | tuple[type, ...], need: str) -> Any:
        if key not in self.data:
            raise MappingError(f"{self.file}: {self.where} needs {key} ({need})")
        return self.get(key, kind, need)

    def topic(self, key: str, required: bool = True) -> str | None:
        need = "a topic name starting with '/'"
        value = self.required(key, str, need) if required else self.get(key, str, need)
        if value is not None and not value.startswith("/"):
            raise self._fail(key, need)
        return value

    def numbers(self, key: str, n: int, default: tuple[float, ...]) -> tuple[float, ...]:
        value = self.get(key, list, f"a list of {n} numbers", list(default))
        if len(value) != n or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        ):
            raise self._fail(key, f"a list of {n} numbers (one per joint)")
        return tuple(float(v) for v in value)

    def table(self, key: str) -> dict[str, Any]:
        return dict(self.get(key, dict, "a table", {}))

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise MappingError(
                f"{self.file}: {self.where} has no key {unknown[0]!r}; "
                f"its keys: {', '.join(sorted(self.used))}"
            )


def _cut(t: _Table) -> Cut:
    by = t.required("by", str, " or ".join(CUTS))
    if by not in CUTS:
        raise t._fail("by", " or ".join(repr(c) for c in CUTS))
    if by == "message":
        cut = Cut(by, topic=t.topic("topic"))
    elif by == "events":
        cut = Cut(by, start=t.topic("start"), end=t.topic("end"))
    else:
        period = t.required("period", (int, float), "a positive number of seconds")
        if not period > 0:
            raise t._fail("period", "a positive number of seconds")
        cut = Cut(by, period=float(period))
    t.done()
    return cut


def _episodes(t: _Table) -> Episodes:
    by = t.get("by", str, "'bag' or 'topic'", "bag")
    if by not in ("bag", "topic"):
        raise t._fail("by", "'bag' or 'topic'")
    episodes = Episodes(by, t.topic("topic") if by == "topic" else None)
    t.done()
    return episodes


def _positive_int(t: _Table, key: str, default: int) -> int:
    value = t.get(key, int, "a positive integer", default)
    if value < 1:
        raise t._fail(key, "a positive integer")
    return value


def _distinct_names(t: _Table, key: str, what: str) -> list[str]:
    """``key``: a non-empty list of distinct non-empty strings."""
    names = t.required(key, list, f"a list of {what}")
    if (
        not names
        or not all(isinstance(n, str) and n for n in names)
        or len(set(names)) != len(names)
    ):
        raise t._fail(key, f"a list of distinct {what}")
    return names


def _joints(t: _Table) -> JointSource:
    topic = t.topic("topic")
    names = _distinct_names(t, "joints", "joint names")
    n = len(names)
    arm = Execution()
    default_range = CONFIGURATION_RANGE if n == len(CONFIGURATION_RANGE[0]) else ((), ())
    default_speed = tuple(arm.speeds) if n == len(arm.speeds) else ()
    low = t.numbers("low", n, default_range[0])
    high = t.numbers("high", n, default_range[1])
    speed = t.numbers("speed", n, default_speed)
    if any(h <= lo for lo, h in zip(low, high, strict=True)) or any(s <= 0 for s in speed):
        raise MappingError(f"{t.file}: {t.where}: need low < high and speed > 0 for every joint")
    rate = t.get("rate", (int, float), "a positive number of samples per second")
    if rate is not None and not rate > 0:
        raise t._fail("rate", "a positive number of samples per second")
    source = JointSource(
        topic,
        tuple(names),
        low,
        high,
        speed,
        _positive_int(t, "angle_bins", 12),
        _positive_int(t, "counts", 160),
        None if rate is None else float(rate),
        t.get("required", bool, "true or false", True),
    )
    t.done()
    return source


def _camera(t: _Table) -> CameraSource:
    target = t.topic("target", required=False)
    select = t.get("select", str, " or ".join(SELECTIONS), "target" if target else "largest")
    if select not in SELECTIONS:
        raise t._fail("select", " or ".join(repr(s) for s in SELECTIONS))
    if (select == "target") != (target is not None):
        raise MappingError(f"{t.file}: {t.where}: select = 'target' goes with a target topic")
    sync = t.get("sync", (int, float), "a number of seconds >= 0", 0.05)
    if sync < 0:
        raise t._fail("sync", "a number of seconds >= 0")
    source = CameraSource(
        t.topic("image"),
        t.topic("depth", required=False),
        target,
        select,
        t.table("camera"),
        t.table("segmenter"),
        t.table("features"),
        t.get("seed", int, "an integer >= 0", 0),
        float(sync),
        t.get("required", bool, "true or false", True),
    )
    t.done()
    return source


def _numeric(t: _Table, sensor: str) -> NumericSource:
    source = NumericSource(sensor, t.topic("topic"), t.get("required", bool, "true or false", True))
    t.done()
    return source


def _command(t: _Table) -> CommandSource:
    topic = t.topic("topic")
    labels = _distinct_names(t, "labels", "motor program names")
    source = CommandSource(topic, tuple(labels), t.get("required", bool, "true or false", True))
    t.done()
    return source


_SENSORS = {"joints": _joints, "camera": _camera, "command": _command}


def _source(t: _Table) -> Source:
    sensor = t.required("sensor", str, "joints, camera, command, reward or array")
    if sensor in _SENSORS:
        return _SENSORS[sensor](t)
    if sensor in ("reward", "array"):
        return _numeric(t, sensor)
    raise t._fail("sensor", "one of joints, camera, command, reward, array")


def read_mapping(path: str | os.PathLike[str]) -> BagMapping:
    """Read and check a mapping file (a :class:`MappingError` names the problem)."""
    file = str(path)
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise MappingError(f"{file}: cannot read the mapping ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise MappingError(f"{file}: not a TOML file ({exc})") from None
    root = _Table(data, "the mapping", file)
    cut = _cut(_Table(root.required("cut", dict, "a table"), "[cut]", file))
    episodes = _episodes(_Table(root.get("episodes", dict, "a table", {}), "[episodes]", file))
    tables = root.required("modalities", dict, "a table of [modalities.NAME] tables")
    if not tables:
        raise MappingError(f"{file}: [modalities] names no modality")
    modalities = {
        name: _source(_Table(table, f"[modalities.{name}]", file)) for name, table in tables.items()
    }
    speech = None
    if "speech" in data:
        s = _Table(root.get("speech", dict, "a table"), "[speech]", file)
        speech = Speech(s.topic("topic"), s.get("tokenizer", str, "a tokenizer name", "unicode"))
        s.done()
    labels = root.table("labels")
    for column, topic in labels.items():
        if not isinstance(topic, str) or not topic.startswith("/"):
            raise MappingError(f"{file}: [labels].{column} must be a topic name starting with '/'")
    agent = root.topic("agent", required=False)
    root.done()
    return BagMapping(cut, episodes, modalities, speech, labels, agent)
