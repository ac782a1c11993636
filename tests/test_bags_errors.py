"""Bags written here message by message (no simulator): the cuts, episodes and sensors of a
mapping on known messages, the image encodings, and every kind of bad recording, which is one
error naming the bag, the topic and the time, with no dataset left behind."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import Writer as Writer2

from cogarch.data import read_dataset
from cogarch.data.learn import learn
from cogarch.tabletop.bags.importer import import_bags
from cogarch.tabletop.bags.mapping import BagError, MappingError, read_mapping
from cogarch.tabletop.bags.read import read_bags
from cogarch.tabletop.bags.ros import typestore
from cogarch.tabletop.world.camera import Camera, CameraConfig
from cogarch.tabletop.world.sensors import joint_histogram
from test_cli import invoke

S = 10**9  # ns per second
T0 = 100 * S
JOINTS = ("a", "b")

Msg = tuple[str, str, float, dict[str, Any]]  # topic, type, seconds from T0, fields


def write_bag(path: Path, messages: Iterable[Msg]) -> Path:
    """A ROS 1 bag (``.bag``) or a ROS 2 bag directory holding ``messages``."""
    version = 1 if path.suffix == ".bag" else 2
    store = typestore(version)
    writer: Any = Writer1(path) if version == 1 else Writer2(path, version=9)
    writer.open()
    connections: dict[str, Any] = {}
    for topic, msgtype, t, fields in sorted(messages, key=lambda m: m[2]):
        if topic not in connections:
            connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
        msg = build(store, msgtype, fields)
        data = (
            store.serialize_ros1(msg, msgtype)
            if version == 1
            else store.serialize_cdr(msg, msgtype)
        )
        writer.write(connections[topic], T0 + int(round(t * S)), data)
    writer.close()
    return path


def build(store: Any, msgtype: str, fields: dict[str, Any]) -> Any:
    cls = store.types[msgtype]
    given = dict(fields)
    if "header" in cls.__dataclass_fields__:
        stamp = store.types["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
        header = store.types["std_msgs/msg/Header"]
        extra = {"seq": 0} if "seq" in header.__dataclass_fields__ else {}
        given["header"] = header(stamp=stamp, frame_id="", **extra)
    if msgtype.endswith("MultiArray"):
        layout = store.types["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        given["layout"] = layout
    return cls(**given)


def joint(t: float, q: tuple[float, float]) -> Msg:
    fields = {
        "name": list(JOINTS),
        "position": np.asarray(q, dtype=np.float64),
        "velocity": np.zeros(0),
        "effort": np.zeros(0),
    }
    return ("/joints", "sensor_msgs/msg/JointState", t, fields)


def string(topic: str, t: float, text: str) -> Msg:
    return (topic, "std_msgs/msg/String", t, {"data": text})


def number(topic: str, t: float, value: float) -> Msg:
    return (topic, "std_msgs/msg/Float64", t, {"data": value})


def array(topic: str, t: float, values: list[float]) -> Msg:
    return (topic, "std_msgs/msg/Float32MultiArray", t, {"data": np.asarray(values, np.float32)})


def image(topic: str, t: float, pixels: np.ndarray, encoding: str) -> Msg:
    h, w = pixels.shape[:2]
    data = np.ascontiguousarray(pixels).view(np.uint8).reshape(-1)
    fields = {
        "height": h,
        "width": w,
        "encoding": encoding,
        "is_bigendian": 0,
        "step": data.size // h,
        "data": data,
    }
    return (topic, "sensor_msgs/msg/Image", t, fields)


MAPPING = """
[cut]
by = "events"
start = "/grasp/start"
end = "/grasp/end"

[episodes]
by = "bag"

[modalities.motion]
sensor = "joints"
topic = "/joints"
joints = ["a", "b"]
low = [-1.0, 0.0]
high = [1.0, 2.0]
speed = [1.0, 0.5]
angle_bins = 4
counts = 40

[modalities.reward]
sensor = "reward"
topic = "/button"
required = false

[modalities.load]
sensor = "array"
topic = "/load"

[speech]
topic = "/speech/text"

[labels]
action = "/truth"
"""


def grasps(n: int, offset: float = 0.0) -> list[Msg]:
    """``n`` grasps a second apart: each a start, joint states at 10 Hz, a load, an end."""
    out: list[Msg] = []
    for k in range(n):
        t = offset + 2.0 * k
        out.append(string("/grasp/start", t, "go"))
        out += [joint(t + 0.1 * i, (0.1 * i * (k + 1), 1.0 + 0.05 * i)) for i in range(6)]
        out.append(array("/load", t + 0.2, [k, 2.0 * k]))
        out.append(array("/load", t + 0.4, [k + 1.0, 0.5]))  # the window's last counts
        out.append(string("/speech/text", t + 0.3, f"grasp number {k}"))
        out.append(string("/truth", t + 0.3, f"grasp{k}"))
        if k % 2 == 0:
            out.append(number("/button", t + 0.5, 1.0 - k))
        out.append(string("/grasp/end", t + 0.55, "done"))
        out.append(joint(t + 1.5, (0.0, 0.0)))  # between grasps: not in any window
    return out


@pytest.fixture
def mapping(tmp_path: Path) -> Path:
    path = tmp_path / "map.toml"
    path.write_text(MAPPING)
    return path


def test_events_windows_make_one_row_per_grasp_with_each_sensor(tmp_path, mapping) -> None:
    first = write_bag(tmp_path / "one.bag", grasps(3))
    second = write_bag(tmp_path / "two", grasps(2, offset=0.25))  # a ROS 2 bag directory
    out = tmp_path / "data"
    import_bags([first, second], mapping, out)
    data = read_dataset(out)
    assert data.n_rows == 5
    assert data.episodes.tolist() == [1, 1, 1, 2, 2]  # one episode per bag
    for row, k in zip(data.observations["motion"], [0, 1, 2, 0, 1], strict=True):
        q = [(0.1 * i * (k + 1), 1.0 + 0.05 * i) for i in range(6)]
        expected = joint_histogram(np.array(q), 10.0, (1.0, 0.5), (-1, 0), (1, 2), 4, 40)
        assert np.array_equal(row, expected)  # the grasp's 6 samples only, at their 10 Hz
    assert data.observations["load"].tolist() == [[1, 0.5], [2, 0.5], [3, 0.5], [1, 0.5], [2, 0.5]]
    # The button's sign, one-hot (negative, zero, positive); no press is a reward of 0.
    assert data.observations["reward"].tolist() == [[0, 0, 1], [0, 1, 0], [1, 0, 0]] + [
        [0, 0, 1],
        [0, 1, 0],
    ]
    assert data.utterances[1] == ("grasp number 1",)
    assert data.labels["action"] == ["grasp0", "grasp1", "grasp2", "grasp0", "grasp1"]


def test_fixed_windows_and_episodes_from_a_topic(tmp_path, mapping) -> None:
    text = mapping.read_text().replace(
        '[cut]\nby = "events"\nstart = "/grasp/start"\nend = "/grasp/end"',
        '[cut]\nby = "fixed"\nperiod = 1.0',
    )
    text = text.replace(
        '[episodes]\nby = "bag"', '[episodes]\nby = "topic"\ntopic = "/grasp/start"'
    )
    text = text.replace("counts = 40", "counts = 40\nrequired = false")  # [1, 2): one sample
    mapping.write_text(text.replace("[modalities.load]", "[modalities.load]\nrequired = false"))
    bag = write_bag(tmp_path / "one.bag", grasps(2))
    data = read_bags([bag], read_mapping(mapping)).dataset
    # From 0 s to the last message at 3.55 s: windows [0, 1), [1, 2), [2, 3), [3, 4).
    assert data.n_rows == 4
    assert data.episodes.tolist() == [1, 1, 2, 2]
    assert data.observations["load"][1].tolist() == [0, 0]  # no load message in [1, 2)
    assert data.observations["motion"][1].sum() == 0 < data.observations["motion"][0].sum()


COMMAND = """
[modalities.program]
sensor = "command"
topic = "/command"
labels = ["reach", "squeeze"]
"""


def test_the_motor_program_run_is_a_one_hot_and_an_unknown_one_is_refused(
    tmp_path, mapping
) -> None:
    mapping.write_text(mapping.read_text() + COMMAND)
    programs = ["squeeze", "reach", "squeeze"]
    messages = grasps(3) + [string("/command", 2.0 * k + 0.05, p) for k, p in enumerate(programs)]
    data = read_bags([write_bag(tmp_path / "one.bag", messages)], read_mapping(mapping)).dataset
    assert data.observations["program"].tolist() == [[0, 1], [1, 0], [0, 1]]
    messages[-1] = string("/command", 4.05, "wave")
    line = fails(tmp_path, mapping, [write_bag(tmp_path / "wave.bag", messages)])
    assert "wave.bag: /command at 4.050 s: 'wave' is not a motor program (reach, squeeze)" in line


COLOUR_MAPPING = """
[cut]
by = "message"
topic = "/step"

[modalities.vision]
sensor = "camera"
image = "/camera/image"
{depth}
select = "{select}"
features = {{ n_words = 4, n_relief_words = 4 }}
"""


def scene() -> tuple[np.ndarray, np.ndarray]:
    """An RGB-D image of a flat table with a red box on it, seen by the default camera."""
    config = CameraConfig()
    camera = Camera(config, client=-1)
    ray = camera.back_project(np.ones((config.height, config.width), np.float32)) - np.asarray(
        config.eye, np.float32
    )
    table = 0.625
    depth = (table - config.eye[2]) / ray[..., 2]
    box = np.zeros(depth.shape, bool)
    box[100:140, 140:190] = True
    depth = np.where(box, (table + 0.06 - config.eye[2]) / ray[..., 2], depth)
    depth = np.round(depth * 1000.0) / 1000.0  # to the millimetre, as a 16UC1 camera has it
    rgb = np.full(depth.shape + (3,), 200, np.uint8)
    rgb[box] = (220, 30, 40)
    rgb[::7] = rgb[::7] // 2  # some texture for the visual words
    return rgb, depth.astype(np.float32)


def camera_bag(path: Path, encoding: str, depth_encoding: str | None) -> Path:
    rgb, depth = scene()
    pixels = {"rgb8": rgb, "bgr8": rgb[:, :, ::-1], "mono8": rgb[:, :, 0]}[encoding]
    messages = [string("/step", 0.0, "")]
    for t in (0.5, 1.5):
        messages += [string("/step", t - 0.1, ""), image("/camera/image", t, pixels, encoding)]
        if depth_encoding == "32FC1":
            messages.append(image("/camera/depth", t, depth.astype("<f4"), "32FC1"))
        elif depth_encoding == "16UC1":
            mm = np.round(depth * 1000).astype("<u2")
            messages.append(image("/camera/depth", t, mm, "16UC1"))
    return write_bag(path, messages[1:])


def vision_rows(tmp_path: Path, name: str, encoding: str, depth: str | None, select: str):
    mapping = tmp_path / f"{name}.toml"
    depth_line = 'depth = "/camera/depth"' if depth else ""
    mapping.write_text(COLOUR_MAPPING.format(depth=depth_line, select=select))
    bag = camera_bag(tmp_path / f"{name}.bag", encoding, depth)
    return read_bags([bag], read_mapping(mapping)).dataset.observations["vision"]


def test_image_encodings_give_the_same_features(tmp_path) -> None:
    rgb = vision_rows(tmp_path, "rgb", "rgb8", "32FC1", "largest")
    assert rgb.shape == (2, 4 + 4 + 27) and rgb.sum() > 0
    assert np.array_equal(vision_rows(tmp_path, "bgr", "bgr8", "16UC1", "largest"), rgb)
    assert np.array_equal(vision_rows(tmp_path, "centre", "rgb8", "16UC1", "centre"), rgb)
    mono = vision_rows(tmp_path, "mono", "mono8", "32FC1", "largest")
    assert not np.array_equal(mono, rgb)  # the colour histogram sees grey
    whole = vision_rows(tmp_path, "whole", "rgb8", None, "largest")  # no depth: the whole image
    assert whole.shape == rgb.shape and not np.array_equal(whole, rgb)


def fails(tmp_path: Path, mapping: Path, bags: list[Path]) -> str:
    """The command's one line for a bad recording (exit 2, no dataset)."""
    out = tmp_path / "data"
    done = invoke("import-bag", *bags, "--map", mapping, "--out", out)
    assert done.returncode == 2, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), done.stderr
    assert not out.exists() and not list(tmp_path.glob(".data*"))
    return lines[0]


def test_bad_recordings_are_one_line_naming_bag_topic_and_time(tmp_path, mapping) -> None:
    good = grasps(2)
    lacking = write_bag(tmp_path / "lacking.bag", [m for m in good if m[0] != "/load"])
    line = fails(tmp_path, mapping, [lacking])
    assert "lacking.bag: /load:" in line and "no such topic" in line
    # A wrong type: the load as a string.
    typed = [string("/load", m[2], "1 2") if m[0] == "/load" else m for m in good]
    line = fails(tmp_path, mapping, [write_bag(tmp_path / "typed.bag", typed)])
    assert "typed.bag: /load: messages of type std_msgs/msg/String" in line
    # A window without a required topic: the second grasp's joint states are lost.
    gap = [m for m in good if not (m[0] == "/joints" and 2.0 <= m[2] < 2.6)]
    line = fails(tmp_path, mapping, [write_bag(tmp_path / "gap.bag", gap)])
    assert "gap.bag: /joints at 2.000 s: no message in observation 2" in line
    # An empty bag, then a truncated one.
    line = fails(tmp_path, mapping, [write_bag(tmp_path / "empty.bag", [])])
    assert "empty.bag: empty bag" in line
    whole = write_bag(tmp_path / "whole.bag", good).read_bytes()
    (tmp_path / "cut.bag").write_bytes(whole[: len(whole) // 2])
    line = fails(tmp_path, mapping, [write_bag(tmp_path / "ok.bag", good), tmp_path / "cut.bag"])
    assert "cut.bag" in line and ("truncated" in line or "not a readable ROS bag" in line)


def test_images_of_changing_size_are_refused(tmp_path) -> None:
    rgb, depth = scene()
    messages = [string("/step", 0.0, ""), string("/step", 1.0, "")]
    messages += [image("/camera/image", 0.5, rgb, "rgb8")]
    messages += [image("/camera/depth", 0.5, depth.astype("<f4"), "32FC1")]
    messages += [image("/camera/image", 1.5, rgb[:200], "rgb8")]
    messages += [image("/camera/depth", 1.5, depth[:200].astype("<f4"), "32FC1")]
    mapping = tmp_path / "map.toml"
    mapping.write_text(COLOUR_MAPPING.format(depth='depth = "/camera/depth"', select="largest"))
    line = fails(tmp_path, mapping, [write_bag(tmp_path / "sizes.bag", messages)])
    assert "sizes.bag: /camera/image at 1.500 s: a 320x200 image" in line


def test_mapping_mistakes_name_the_key(tmp_path, mapping) -> None:
    text = mapping.read_text()
    for change, message in (
        (("counts = 40", "cuonts = 40"), "[modalities.motion] has no key 'cuonts'"),
        (('sensor = "array"', 'sensor = "sonar"'), "[modalities.load].sensor must be one of"),
        (('topic = "/load"', 'topic = "load"'), "[modalities.load].topic must be a topic name"),
        (("low = [-1.0, 0.0]", "low = [-1.0]"), "[modalities.motion].low must be a list of 2"),
    ):
        mapping.write_text(text.replace(*change))
        with pytest.raises(MappingError, match=message.replace("[", r"\[").replace(".", r"\.")):
            read_mapping(mapping)
    mapping.write_text(text)
    with pytest.raises(BagError, match="no bag to import"):
        read_bags([], read_mapping(mapping))


EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "bags"
ARM = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7", "finger_joint1")


def test_the_real_set_up_mapping_reads_its_topics_and_learns(tmp_path) -> None:
    """examples/bags/realsense.toml on a bag of its topics (RealSense-style 16UC1 depth, a
    bgr8 colour stream at 15 Hz, joint states at 50 Hz), learnt with examples/bags/agent.toml."""
    rgb, depth = scene()
    mm = np.round(depth * 1000).astype("<u2")
    mm[:5] = 0  # no reading on the top rows
    messages: list[Msg] = []
    for k in range(4):
        t = 3.0 * k
        messages.append(string("/grasp/started", t, ""))
        for i in range(50):
            q = np.array([0.1, 0.2, 0.0, -1.0, 0.0, 1.5, 0.0, 0.04]) + 0.01 * i * (k % 2)
            fields = {
                "name": list(ARM),
                "position": q,
                "velocity": np.zeros(0),
                "effort": np.zeros(0),
            }
            messages.append(("/joint_states", "sensor_msgs/msg/JointState", t + 0.02 * i, fields))
        for f in range(15):
            messages.append(image("/camera/color/image_raw", t + f / 15, rgb[:, :, ::-1], "bgr8"))
            messages.append(
                image("/camera/aligned_depth_to_color/image_raw", t + f / 15 + 0.01, mm, "16UC1")
            )
        messages.append(string("/speech/text", t + 0.5, ["a red box", "you shook it"][k % 2]))
        messages.append(number("/reward_button", t + 0.9, (-1.0) ** k))
        messages.append(string("/grasp/ended", t + 1.0, ""))
    bag = write_bag(tmp_path / "session.bag", messages)
    data = tmp_path / "data"
    import_bags([bag], EXAMPLES / "realsense.toml", data)
    dataset = read_dataset(data)
    assert dataset.n_rows == 4 and dataset.dims["motion"] == 8 * (12 + 5)
    assert dataset.observations["vision"].sum(axis=1).min() > 0  # the box was found each time
    assert dataset.observations["reward"].argmax(axis=1).tolist() == [2, 0, 2, 0]
    assert dataset.utterances[1] == ("you shook it",)
    # Still (k even) and moving (k odd) grasps give different joint histograms.
    motion = dataset.observations["motion"]
    assert np.array_equal(motion[0], motion[2]) and not np.array_equal(motion[0], motion[1])
    results = learn(data, EXAMPLES / "agent.toml", tmp_path / "run", seed=0)
    assert results["data"]["n_rows"] == 4
