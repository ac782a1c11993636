"""ROS bags → observations: the rows of a dataset directory (``cogarch import-bag``).

Each bag (a ROS 1 ``.bag`` file or a ROS 2 bag directory) is read on its own, its topics and
message types checked against the mapping (:mod:`cogarch.tabletop.bags.mapping`) before any
row is made. The recording is cut into windows (one per observation, ``[cut]``), and every
modality's row of a window is what its sensor makes of the window's messages, with the
simulated robot's own sensing code (paper §4.1): the joint-trajectory histogram of the arm's
motion (:func:`~cogarch.tabletop.world.sensors.joint_histogram`), the tabletop segmentation of
the head camera's RGB-D image (:class:`~cogarch.tabletop.world.perception.TabletopSegmenter`)
and the bag-of-features histogram of the object acted on
(:class:`~cogarch.tabletop.world.features.BovwColourExtractor`, its codebook learnt on the
candidates of the images the import uses, §3.1.1), the reward's sign, a numeric array as it is.
Only the images the windows use are decoded, so a camera streaming at 30 Hz costs its reading,
not its segmentation.

Times are the bags' log times; a message belongs to the window ``[start, end)``. Every
problem of a recording is one :class:`~cogarch.tabletop.bags.mapping.BagError` naming the bag,
the topic and the time (seconds from the bag's first message).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import ReaderError as Ros1ReaderError
from rosbags.rosbag2 import ReaderError as Ros2ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import TypesysError

from cogarch.data import Dataset
from cogarch.errors import CogarchError
from cogarch.language.tokenize import tokenize
from cogarch.tabletop.bags.mapping import (
    BagError,
    BagMapping,
    CameraSource,
    CommandSource,
    JointSource,
    MappingError,
    NumericSource,
)
from cogarch.tabletop.bags.ros import (
    ARRAY_TYPES,
    IMAGE,
    JOINT_STATE,
    NUMBER_TYPES,
    ROI,
    STRING,
    typestore,
)
from cogarch.tabletop.names import REWARD_SIGNS, reward_sign
from cogarch.tabletop.world.camera import Camera, CameraConfig, Frame
from cogarch.tabletop.world.features import BovwColourExtractor, FeatureExtractor
from cogarch.tabletop.world.perception import Candidate, Crop, SegmenterConfig, TabletopSegmenter
from cogarch.tabletop.world.sensors import joint_histogram

__all__ = ["Imported", "read_bags"]

_READ_ERRORS = (AnyReaderError, Ros1ReaderError, Ros2ReaderError, SerdeError, TypesysError)
COLOUR_ENCODINGS = {"rgb8": 3, "bgr8": 3, "mono8": 1}  # bytes per pixel
DEPTH_ENCODINGS = {"16UC1": 2, "32FC1": 4}  # millimetres, metres
Box = tuple[int, int, int, int]
#: A message's value for the rows, from the message and its time (ns; to name it in errors).
Decoder = Callable[[Any, int], Any]


@dataclass(frozen=True)
class Imported:
    """What the bags hold: the dataset and, when the mapping names an ``agent`` topic, the
    recorded agent configuration (a mapping for ``agent.json``)."""

    dataset: Dataset
    agent: dict[str, Any] | None


@dataclass
class _Stream:
    """One topic of one bag: the log times (ns) and the decoded messages (None for images,
    read only when a window uses them)."""

    topic: str
    msgtype: str
    times: np.ndarray
    values: list[Any]

    def between(self, start: int, end: int) -> slice:
        return slice(
            int(np.searchsorted(self.times, start, "left")),
            int(np.searchsorted(self.times, end, "left")),
        )

    def latest(self, before: int, inclusive: bool = False) -> int | None:
        """Index of the last message before ``before`` (or at it, ``inclusive``)."""
        i = int(np.searchsorted(self.times, before, "right" if inclusive else "left")) - 1
        return i if i >= 0 else None


@dataclass(frozen=True)
class _View:
    """The camera image a window's vision row comes from: which bag, the colour and depth
    message indices, and the target box (None: choose by the mapping's ``select``)."""

    bag: int
    topic: str
    image: int
    depth: int | None
    box: Box | None
    time: int

    @property
    def key(self) -> tuple[int, str, int, int | None]:
        return (self.bag, self.topic, self.image, self.depth)


class _Bag:
    """One open bag: its streams for the mapping's topics."""

    def __init__(self, index: int, path: Path, reader: AnyReader) -> None:
        self.index, self.path, self.name, self.reader = index, path, str(path), reader
        if reader.message_count == 0:
            raise BagError(f"{self.name}: empty bag (no message)")
        self.start, self.end = int(reader.start_time), int(reader.end_time)
        self.connections = {c.topic: c for c in reader.connections}
        self.streams: dict[str, _Stream] = {}

    def at(self, t: int) -> str:
        return f"{(t - self.start) / 1e9:.3f} s"

    def fail(self, topic: str, t: int | None, problem: str) -> BagError:
        when = "" if t is None else f" at {self.at(t)}"
        return BagError(f"{self.name}: {topic}{when}: {problem}")

    def check(self, topic: str, types: Collection[str] | None, use: str) -> None:
        """``topic`` is in the bag, of one of ``types`` (None: any type)."""
        if topic not in self.connections:
            known = ", ".join(sorted(self.connections)) or "none"
            raise BagError(
                f"{self.name}: {topic}: the mapping's {use} reads it, but the bag has no such "
                f"topic (topics: {known})"
            )
        msgtype = self.connections[topic].msgtype
        if types is not None and msgtype not in types:
            expected = " or ".join(sorted(types)) if len(types) < 4 else "a std_msgs number"
            raise BagError(
                f"{self.name}: {topic}: messages of type {msgtype}, but the mapping's {use} "
                f"reads {expected}"
            )

    def read(self, decoders: dict[str, Decoder | None]) -> None:
        """Read every topic of ``decoders`` (topic → decode(msg, t) or None: times only)."""
        wanted = [self.connections[t] for t in decoders]
        times: dict[str, list[int]] = {t: [] for t in decoders}
        values: dict[str, list[Any]] = {t: [] for t in decoders}
        try:
            for connection, t, raw in self.reader.messages(connections=wanted):
                topic = connection.topic
                decode = decoders[topic]
                times[topic].append(int(t))
                if decode is None:
                    values[topic].append(None)
                else:
                    values[topic].append(
                        decode(self.reader.deserialize(raw, connection.msgtype), t)
                    )
        except _READ_ERRORS as exc:
            raise BagError(f"{self.name}: truncated or unreadable bag ({exc})") from None
        for topic in decoders:
            order = np.argsort(np.asarray(times[topic], dtype=np.int64), kind="stable")
            self.streams[topic] = _Stream(
                topic,
                self.connections[topic].msgtype,
                np.asarray(times[topic], dtype=np.int64)[order],
                [values[topic][i] for i in order],
            )

    def fetch(self, wanted: dict[str, set[int]]) -> dict[tuple[str, int], Any]:
        """The messages ``wanted`` (topic → indices in its stream), read in one pass over
        their topics and decoded (the others are skipped undecoded)."""
        connections = [self.connections[topic] for topic in wanted]
        seen = dict.fromkeys(wanted, -1)
        out = {}
        try:
            for connection, _, raw in self.reader.messages(connections=connections):
                topic = connection.topic
                seen[topic] += 1
                if seen[topic] in wanted[topic]:
                    out[topic, seen[topic]] = self.reader.deserialize(raw, connection.msgtype)
        except _READ_ERRORS as exc:
            raise BagError(f"{self.name}: truncated or unreadable bag ({exc})") from None
        return out


def _number(bag: _Bag, topic: str) -> Decoder:
    def decode(msg: Any, t: int) -> float:
        value = float(msg.data)
        if not np.isfinite(value):
            raise bag.fail(topic, t, f"{value} is not a finite number")
        return value

    return decode


def _array(bag: _Bag, topic: str) -> Decoder:
    def decode(msg: Any, t: int) -> np.ndarray:
        row = np.atleast_1d(np.asarray(msg.data, dtype=np.float64))
        if row.ndim != 1 or not np.all(np.isfinite(row)) or np.any(row < 0):
            raise bag.fail(topic, t, "a row must be finite numbers >= 0")
        return row

    return decode


def _joints(bag: _Bag, source: JointSource) -> Decoder:
    def decode(msg: Any, t: int) -> np.ndarray:
        names = list(msg.name)
        missing = [j for j in source.joints if j not in names]
        if missing:
            raise bag.fail(source.topic, t, f"no position of joint {missing[0]!r} (has {names})")
        position = np.asarray(msg.position, dtype=np.float64)
        if len(position) != len(names):
            raise bag.fail(source.topic, t, f"{len(names)} names but {len(position)} positions")
        return position[[names.index(j) for j in source.joints]]

    return decode


def _roi(msg: Any, t: int) -> Box:
    del t
    x, y = int(msg.x_offset), int(msg.y_offset)
    return (y, x, y + int(msg.height), x + int(msg.width))


def _text(msg: Any, t: int) -> str:
    del t
    return str(msg.data)


def _pixels(bag: _Bag, topic: str, msg: Any, t: int, sizes: dict[str, int]) -> np.ndarray:
    """An Image message's rows (H, W * bytes per pixel) uint8, its encoding one of ``sizes``
    (encoding → bytes per pixel)."""
    h, w, encoding = int(msg.height), int(msg.width), str(msg.encoding)
    if encoding not in sizes:
        raise bag.fail(topic, t, f"image encoding {encoding!r}; read are {', '.join(sizes)}")
    size, step = sizes[encoding], int(msg.step)
    data = np.asarray(msg.data, dtype=np.uint8)
    if step < w * size or data.size < h * step:
        raise bag.fail(topic, t, f"a {w}x{h} {encoding} image needs {h * w * size} bytes")
    return np.ascontiguousarray(data[: h * step].reshape(h, step)[:, : w * size])


def _colour(bag: _Bag, topic: str, msg: Any, t: int) -> np.ndarray:
    """RGB (H, W, 3) uint8 of an rgb8, bgr8 or mono8 image."""
    pixels = _pixels(bag, topic, msg, t, COLOUR_ENCODINGS)
    h, w = int(msg.height), int(msg.width)
    if msg.encoding == "mono8":
        return np.repeat(pixels[:, :, None], 3, axis=2)
    rgb = pixels.reshape(h, w, 3)
    return np.ascontiguousarray(rgb[:, :, ::-1] if msg.encoding == "bgr8" else rgb)


def _depth(bag: _Bag, topic: str, msg: Any, t: int, far: float) -> np.ndarray:
    """Metric depth (H, W) float32, ``far`` where the sensor saw nothing (0, NaN, inf)."""
    rows = _pixels(bag, topic, msg, t, DEPTH_ENCODINGS)
    order = ">" if msg.is_bigendian else "<"
    millimetres = msg.encoding == "16UC1"
    values = rows.view(f"{order}u2" if millimetres else f"{order}f4")
    values = values.reshape(int(msg.height), int(msg.width))
    depth = values.astype(np.float32)
    if millimetres:
        depth /= np.float32(1000.0)
    return np.where(np.isfinite(depth) & (depth > 0), depth, np.float32(far)).astype(np.float32)


def _windows(bag: _Bag, mapping: BagMapping) -> list[tuple[int, int]]:
    cut = mapping.cut
    if cut.by == "message":
        assert cut.topic is not None
        times = bag.streams[cut.topic].times
        if len(times) == 0:
            raise bag.fail(cut.topic, None, "no message, so no observation")
        ends = [*times[1:].tolist(), bag.end + 1]
        return list(zip(times.tolist(), ends, strict=True))
    if cut.by == "events":
        assert cut.start is not None and cut.end is not None
        starts, ends = bag.streams[cut.start].times, bag.streams[cut.end].times
        windows = []
        for i, s in enumerate(starts.tolist()):
            k = int(np.searchsorted(ends, s, "right"))
            following = starts[i + 1] if i + 1 < len(starts) else None
            if k == len(ends) or (following is not None and ends[k] >= following):
                raise bag.fail(cut.start, s, f"this start has no {cut.end} before the next start")
            windows.append((s, int(ends[k]) + 1))
        if not windows:
            raise bag.fail(cut.start, None, "no message, so no observation")
        return windows
    assert cut.period is not None
    period = int(round(cut.period * 1e9))
    return [(t, t + period) for t in range(bag.start, bag.end + 1, period)]


class _Import:
    """One import: the bags opened one after the other, the rows gathered."""

    def __init__(self, mapping: BagMapping) -> None:
        self.mapping = mapping
        self.rows: dict[str, list[np.ndarray | None]] = {m: [] for m in mapping.modalities}
        self.views: list[tuple[str, _View | None]] = []  # (modality, view) per row of a camera
        self.utterances: list[tuple[str, ...]] = []
        self.episodes: list[int] = []
        self.labels: dict[str, list[str]] = {c: [] for c in mapping.labels}
        self.agent: dict[str, Any] | None = None
        self.frames: dict[tuple[int, str, int, int | None], tuple[Frame, str]] = {}
        self.sizes: dict[str, tuple[int, int, str]] = {}  # per image topic: the first image's
        self.episode_offset = 0  # episode messages in the bags before

    # ---------------------------------------------------------------- one bag
    def bag(self, index: int, path: Path) -> None:
        if not path.exists():
            raise BagError(f"{path}: no such bag (a ROS 1 .bag file or a ROS 2 bag directory)")
        try:
            reader = AnyReader([path], default_typestore=typestore(2))
            reader.open()
        except _READ_ERRORS as exc:
            raise BagError(f"{path}: not a readable ROS bag ({exc})") from None
        try:
            bag = _Bag(index, path, reader)
            bag.read(self._decoders(bag))
            self._rows(bag)
            self._frames(bag)
        finally:
            reader.close()

    def _decoders(self, bag: _Bag) -> dict[str, Decoder | None]:
        m = self.mapping
        decoders: dict[str, Decoder | None] = {}
        for topic in m.cut.topics():
            bag.check(topic, None, "[cut]")
            decoders[topic] = None
        if m.episodes.topic is not None:
            t = m.episodes.topic
            bag.check(t, None, "[episodes]")
            decoders[t] = None
        for name, source in m.modalities.items():
            use = f"modalities.{name}"
            if isinstance(source, JointSource):
                bag.check(source.topic, (JOINT_STATE,), use)
                decoders[source.topic] = _joints(bag, source)
            elif isinstance(source, CameraSource):
                bag.check(source.image, (IMAGE,), use)
                decoders[source.image] = None
                if source.depth is not None:
                    bag.check(source.depth, (IMAGE,), use)
                    decoders[source.depth] = None
                if source.target is not None:
                    bag.check(source.target, (ROI,), use)
                    decoders[source.target] = _roi
            elif isinstance(source, CommandSource):
                bag.check(source.topic, (STRING,), use)
                decoders[source.topic] = _text
            elif source.sensor == "reward":
                bag.check(source.topic, NUMBER_TYPES, use)
                decoders[source.topic] = _number(bag, source.topic)
            else:
                bag.check(source.topic, ARRAY_TYPES, use)
                decoders[source.topic] = _array(bag, source.topic)
        if m.speech is not None:
            bag.check(m.speech.topic, (STRING,), "[speech]")
            decoders[m.speech.topic] = _text
        for column, topic in m.labels.items():
            bag.check(topic, (STRING,), f"labels.{column}")
            decoders[topic] = _text
        if m.agent is not None:
            bag.check(m.agent, (STRING,), "agent")
            decoders[m.agent] = _text
        return decoders

    def _rows(self, bag: _Bag) -> None:
        m = self.mapping
        if m.agent is not None and self.agent is None:
            stream = bag.streams[m.agent]
            if stream.values:
                try:
                    self.agent = json.loads(stream.values[0])
                except ValueError as exc:
                    raise bag.fail(m.agent, int(stream.times[0]), f"not JSON ({exc})") from None
        for number, (start, end) in enumerate(_windows(bag, m), start=1):
            self.episodes.append(self._episode(bag, start))
            for name, source in m.modalities.items():
                self.rows[name].append(self._row(bag, name, source, start, end, number))
            if m.speech is not None:
                self.utterances.append(self._heard(bag, start, end))
            for column, topic in m.labels.items():
                stream = bag.streams[topic]
                span = stream.between(start, end)
                self.labels[column].append(stream.values[span][-1] if stream.values[span] else "")
        if m.episodes.topic is not None:
            self.episode_offset += len(bag.streams[m.episodes.topic].times)

    def _episode(self, bag: _Bag, start: int) -> int:
        """The window's episode id: the bag's number, or the episode messages so far (the
        rows at a bag's start before its first one continue the previous bag's episode)."""
        m = self.mapping
        if m.episodes.topic is None:
            return bag.index + 1
        stream = bag.streams[m.episodes.topic]
        episode = self.episode_offset + int(np.searchsorted(stream.times, start, "right"))
        if episode == 0:
            raise bag.fail(m.episodes.topic, start, "an observation before the first episode")
        return episode

    def _missing(self, bag: _Bag, topic: str, start: int, end: int, number: int) -> BagError:
        return bag.fail(
            topic,
            start,
            f"no message in observation {number} (from {bag.at(start)} to {bag.at(end)}), "
            "and the mapping requires one",
        )

    def _row(
        self, bag: _Bag, name: str, source: Any, start: int, end: int, number: int
    ) -> np.ndarray | None:
        if isinstance(source, JointSource):
            stream = bag.streams[source.topic]
            span = stream.between(start, end)
            samples, times = stream.values[span], stream.times[span]
            if len(samples) < 2:
                if source.required:
                    raise self._missing(bag, source.topic, start, end, number)
                samples = []
            rate = source.rate
            if rate is None and len(samples) >= 2:
                rate = 1e9 / float(np.median(np.diff(times)))
            q = np.asarray(samples, dtype=np.float64).reshape(len(samples), len(source.joints))
            return joint_histogram(
                q,
                rate or 1.0,
                source.speed,
                source.low,
                source.high,
                source.angle_bins,
                source.counts,
            )
        if isinstance(source, CameraSource):
            self.views.append((name, self._view(bag, source, start, end, number)))
            return None  # filled in once the codebook is learnt
        if isinstance(source, CommandSource):
            return self._command(bag, source, start, end, number)
        assert isinstance(source, NumericSource)
        stream = bag.streams[source.topic]
        values = stream.values[stream.between(start, end)]
        if not values and source.required:
            raise self._missing(bag, source.topic, start, end, number)
        if source.sensor == "reward":
            row = np.zeros(len(REWARD_SIGNS))
            row[REWARD_SIGNS.index(reward_sign(float(sum(values))))] = 1.0
            return row
        if values:
            return values[-1]
        return None  # no message, not required: zeros as wide as the others

    def _command(
        self, bag: _Bag, source: CommandSource, start: int, end: int, number: int
    ) -> np.ndarray:
        """The one-hot of the window's last motor program (zeros when none, not required)."""
        stream = bag.streams[source.topic]
        span = stream.between(start, end)
        row = np.zeros(len(source.labels))
        if not stream.values[span]:
            if source.required:
                raise self._missing(bag, source.topic, start, end, number)
            return row
        program = stream.values[span][-1]
        if program not in source.labels:
            at = int(stream.times[span][-1])
            known = ", ".join(source.labels)
            raise bag.fail(source.topic, at, f"{program!r} is not a motor program ({known})")
        row[source.labels.index(program)] = 1.0
        return row

    def _view(
        self, bag: _Bag, source: CameraSource, start: int, end: int, number: int
    ) -> _View | None:
        images = bag.streams[source.image]
        box, at = None, end
        if source.target is not None:
            targets = bag.streams[source.target]
            i = targets.latest(end)
            if i is None:
                if source.required:
                    raise self._missing(bag, source.target, start, end, number)
                return None
            box, at = targets.values[i], int(targets.times[i])
            j = images.latest(at, inclusive=True)
        else:
            j = images.latest(end)
            if j is not None and images.times[j] < start:
                j = None
        if j is None:
            if source.required:
                raise self._missing(bag, source.image, start, at, number)
            return None
        t = int(images.times[j])
        depth = None
        if source.depth is not None:
            stream = bag.streams[source.depth]
            if len(stream.times) == 0:
                raise self._missing(bag, source.depth, start, end, number)
            k = int(np.argmin(np.abs(stream.times - t)))
            if abs(int(stream.times[k]) - t) > source.sync * 1e9:
                raise bag.fail(
                    source.depth, t, f"no depth image within {source.sync} s of the colour image"
                )
            depth = k
        return _View(bag.index, source.image, j, depth, box, t)

    def _frames(self, bag: _Bag) -> None:
        """Decode the images this bag's windows use (each once)."""
        wanted: dict[str, set[int]] = {}
        for name, view in self.views:
            source = self.mapping.modalities[name]
            if view is not None and view.bag == bag.index:
                assert isinstance(source, CameraSource)
                wanted.setdefault(source.image, set()).add(view.image)
                if view.depth is not None and source.depth is not None:
                    wanted.setdefault(source.depth, set()).add(view.depth)
        messages = bag.fetch(wanted) if wanted else {}
        for name, view in self.views:
            if view is None or view.bag != bag.index:
                continue
            if view.key in self.frames:
                continue
            source = self.mapping.modalities[name]
            assert isinstance(source, CameraSource)
            rgb = _colour(bag, source.image, messages[source.image, view.image], view.time)
            h, w = rgb.shape[:2]
            first = self.sizes.setdefault(
                source.image, (h, w, f"{bag.name} at {bag.at(view.time)}")
            )
            if first[:2] != (h, w):
                raise bag.fail(
                    source.image,
                    view.time,
                    f"a {w}x{h} image, but the images before were {first[1]}x{first[0]} "
                    f"({first[2]}); the camera's images must keep one size",
                )
            far = float(source.camera.get("far", CameraConfig.far))
            if view.depth is None:
                depth = np.full((h, w), far, dtype=np.float32)
            else:
                t = int(bag.streams[source.depth].times[view.depth])
                depth = _depth(bag, source.depth, messages[source.depth, view.depth], t, far)
                if depth.shape != (h, w):
                    raise bag.fail(
                        source.depth,
                        t,
                        f"a {depth.shape[1]}x{depth.shape[0]} depth image for a {w}x{h} colour "
                        "image",
                    )
            self.frames[view.key] = (
                Frame(rgb, depth),
                f"{bag.name}: {source.image} at {bag.at(view.time)}",
            )

    def _heard(self, bag: _Bag, start: int, end: int) -> tuple[str, ...]:
        speech = self.mapping.speech
        assert speech is not None
        stream = bag.streams[speech.topic]
        span = stream.between(start, end)
        heard = []
        for text, t in zip(stream.values[span], stream.times[span].tolist(), strict=True):
            try:
                words = tokenize(text, None, speech.tokenizer)
            except CogarchError as exc:
                raise bag.fail(speech.topic, t, str(exc)) from None
            if words:
                heard.append(" ".join(words))
        return tuple(heard)

    # ---------------------------------------------------------------- vision
    def vision(self, extractor: FeatureExtractor | None) -> None:
        """Per camera modality: segment the images used, learn the codebook on their
        candidates (unless ``extractor`` is given), make the vision rows."""
        for name in dict.fromkeys(n for n, _ in self.views):
            source = self.mapping.modalities[name]
            assert isinstance(source, CameraSource)
            views = [v for n, v in self.views if n == name]
            segment = self._segmenter(source)
            found: dict[tuple[int, str, int, int | None], list[Candidate]] = {}
            for view in views:
                if view is not None and view.key not in found:
                    frame, where = self.frames[view.key]
                    found[view.key] = segment(frame, where, source.depth is not None)
            features = extractor
            if features is None:
                features = _fit(name, source, [c.crop for cs in found.values() for c in cs])
            rows = self.rows[name]
            for i, view in enumerate(views):
                if view is None:
                    rows[i] = np.zeros(features.dim)
                else:
                    chosen = _choose(
                        found[view.key], source.select, view.box, self.frames[view.key]
                    )
                    rows[i] = features.transform([chosen.crop])[0].astype(np.float64)

    def _segmenter(self, source: CameraSource):
        h, w, _ = self.sizes[source.image]
        try:
            config = CameraConfig(**{**source.camera, "width": w, "height": h})
            segmenter = TabletopSegmenter(
                Camera(config, client=-1), SegmenterConfig(**source.segmenter)
            )
        except (TypeError, CogarchError) as exc:
            raise MappingError(f"{source.image}: camera or segmenter settings: {exc}") from None

        def segment(frame: Frame, where: str, has_depth: bool) -> list[Candidate]:
            if not has_depth:  # the whole image is the object (a camera that sees only it)
                return [_whole(frame, segmenter.config.crop_size)]
            try:
                return segmenter.segment(frame)
            except CogarchError as exc:
                raise BagError(f"{where}: {exc}") from None

        return segment

    # ---------------------------------------------------------------- the dataset
    def dataset(self) -> Dataset:
        observations = {}
        for name, rows in self.rows.items():
            widths = {len(r) for r in rows if r is not None}
            if len(widths) > 1:
                raise BagError(
                    f"modalities.{name}: rows of {sorted(widths)} values; one width per modality"
                )
            width = widths.pop() if widths else 1
            observations[name] = np.stack([np.zeros(width) if r is None else r for r in rows])
        return Dataset(
            observations,
            utterances=self.utterances if self.mapping.speech is not None else None,
            episodes=np.asarray(self.episodes, dtype=np.int64),
            labels=self.labels or None,
        )


def _fit(name: str, source: CameraSource, crops: list[Crop]) -> FeatureExtractor:
    """The codebook learnt on the candidates of the bags' own images (§3.1.1)."""
    if not crops:
        raise BagError(f"{source.image}: no object found in any image the import uses")
    try:
        extractor = BovwColourExtractor(random_state=source.seed, **source.features)
    except TypeError as exc:
        raise MappingError(f"modalities.{name}.features: {exc}") from None
    return extractor.fit(crops)


def _whole(frame: Frame, size: int) -> Candidate:
    h, w = frame.depth.shape
    rgb = cv2.resize(frame.rgb, (size, size), interpolation=cv2.INTER_AREA)
    crop = Crop(rgb, np.zeros((size, size), np.float32), np.ones((size, size), bool))
    return Candidate(np.ones((h, w), bool), (0, 0, h, w), np.zeros(3), crop)


def _iou(a: Box, b: Box) -> float:
    rows = max(0, min(a[2], b[2]) - max(a[0], b[0]))
    cols = max(0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = rows * cols
    area = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / area if area > 0 else 0.0


def _choose(
    found: list[Candidate], select: str, box: Box | None, frame: tuple[Frame, str]
) -> Candidate:
    where = frame[1]
    if not found:
        raise BagError(f"{where}: no object found in the image")
    if select == "target":
        assert box is not None
        overlap = [_iou(c.bbox, box) for c in found]
        best = int(np.argmax(overlap))
        if overlap[best] < 0.5:
            raise BagError(f"{where}: no object found under the target box {box}")
        return found[best]
    if select == "largest":
        return max(found, key=lambda c: int(c.mask.sum()))
    h, w = frame[0].depth.shape
    return min(
        found,
        key=lambda c: (
            ((c.bbox[0] + c.bbox[2]) / 2 - h / 2) ** 2 + ((c.bbox[1] + c.bbox[3]) / 2 - w / 2) ** 2
        ),
    )


def read_bags(
    paths: Sequence[str | os.PathLike[str]],
    mapping: BagMapping,
    extractor: FeatureExtractor | None = None,
) -> Imported:
    """The observations of ``paths`` (in order: their rows follow one another) by ``mapping``.

    ``extractor``: an already fitted feature extractor for the camera modalities; by default a
    :class:`~cogarch.tabletop.world.features.BovwColourExtractor` learns its codebook on the
    candidates of the images the import uses (seeded by the mapping's ``seed``).
    """
    if not paths:
        raise BagError("no bag to import")
    job = _Import(mapping)
    for index, path in enumerate(paths):
        job.bag(index, Path(path))
    job.vision(extractor)
    return Imported(job.dataset(), job.agent)
