"""The simulated robot records ROS bags, as a real robot would (``--record-bag PATH``).

:class:`BagRecorder` writes the topics of :data:`TOPICS` while the robot learns: the arm's joint
states at the encoders' rate while it moves (what :func:`~cogarch.tabletop.world.arm.execute`
recorded), the head camera's colour (``rgb8``) and depth (``32FC1``, metres) images each time
the robot looks at the desk (the image it sensed the toys in: on an unchanged desk the simulated
camera keeps the last render's candidates and features, so the bag holds that render, not the
re-jittered view, docs/world.md), the box of the toy it picks up (``sensor_msgs/RegionOfInterest``
in the image it chose from), the partner's reward and utterances, an event at every step and
every episode, the true category, motion, reward sign and toy of every step (for labels only)
and, once, the robot's agent configuration as JSON. ``examples/bags/sim.toml`` maps these
topics back to the rows the robot learnt, so that ``cogarch import-bag`` gives the dataset
``cogarch teach --export`` writes.

Time runs on a simulated clock from :data:`START`: a step begins with its events, the joint
states follow ``1 / rate`` s apart, the partner answers :data:`ANSWER_S` after the motion ends,
the camera looks :data:`LOOK_S` after it, and the next step begins :data:`NEXT_S` after it. A
path ending in ``.bag`` is a ROS 1 bag (bz2 chunks), any other a ROS 2 bag directory (SQLite,
zstd); either is written under a temporary name and renamed when the recording closes, so a
killed run leaves no bag that looks whole.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Final

import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import Writer as Writer2
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

from cogarch.agent import AgentConfig
from cogarch.errors import InputError
from cogarch.tabletop.bags.ros import IMAGE, JOINT_STATE, ROI, STRING, typestore
from cogarch.tabletop.names import reward_sign
from cogarch.tabletop.world.camera import Frame
from cogarch.tabletop.world.env import TabletopEnv

__all__ = ["ANSWER_S", "JOINTS", "LOOK_S", "NEXT_S", "START", "TOPICS", "BagRecorder"]

#: The topics recorded, by what they carry, with their message types.
TOPICS: Final = {
    "joints": ("/joint_states", JOINT_STATE),
    "command": ("/arm/command", STRING),
    "image": ("/head_camera/color/image_raw", IMAGE),
    "depth": ("/head_camera/depth/image_raw", IMAGE),
    "target": ("/head_camera/target", ROI),
    "speech": ("/speech/text", STRING),
    "reward": ("/reward", "std_msgs/msg/Float64"),
    "step": ("/cogarch/step", "std_msgs/msg/UInt32"),
    "episode": ("/cogarch/episode", "std_msgs/msg/UInt32"),
    "object": ("/cogarch/truth/object", STRING),
    "motion": ("/cogarch/truth/motion", STRING),
    "reward_sign": ("/cogarch/truth/reward", STRING),
    "object_id": ("/cogarch/truth/object_id", STRING),
    "agent": ("/cogarch/agent", STRING),
}
#: The arm's joint names in the JointState messages: its 7 joints and the gripper's opening.
JOINTS: Final = (*(f"iiwa_joint_{i}" for i in range(1, 8)), "gripper")
START: Final = 1_767_225_600 * 10**9  # 2026-01-01 00:00 UTC, in ns
ANSWER_S: Final = 0.5
LOOK_S: Final = 1.0
NEXT_S: Final = 1.5
_FRAME_ID = "head_camera"

Message = tuple[str, int, Any]  # topic, time (ns), message


def _ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


class BagRecorder:
    """A ROS bag of the simulated robot's session at ``path`` (see the module docstring).

    ``env``: the world, just reset (its first look is recorded); ``agent``: the robot's agent
    configuration, recorded as JSON so that the imported dataset can be learnt with it.
    """

    def __init__(self, path: str | os.PathLike[str], env: TabletopEnv, agent: AgentConfig) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise InputError(f"--record-bag {self.path} exists already; give a new path")
        self.version = 1 if self.path.suffix == ".bag" else 2
        self.store = typestore(self.version)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.tmp-", dir=self.path.parent))
        target = self._tmp / self.path.name
        if self.version == 1:
            self._writer: Writer1 | Writer2 = Writer1(target)
            self._writer.set_compression(Writer1.CompressionFormat.BZ2)
        else:
            self._writer = Writer2(target, version=9)
            self._writer.set_compression(CompressionMode.FILE, CompressionFormat.ZSTD)
        self._writer.open()
        self._connections = {
            key: self._writer.add_connection(topic, msgtype, typestore=self.store)
            for key, (topic, msgtype) in TOPICS.items()
        }
        self.rate = env.execution.rate
        self._clock = START
        self._seq = 0
        self._steps = 0
        self._episode: int | None = None
        self._pending: tuple[list[Message], int, Frame] | None = None
        self._write(
            [
                ("agent", START, self._string(json.dumps(agent.to_dict(), indent=1))),
                *self._look(env, START),
            ]
        )

    # ------------------------------------------------------------------ messages
    def _type(self, name: str) -> Any:
        return self.store.types[name]

    def _header(self, t: int) -> Any:
        stamp = self._type("builtin_interfaces/msg/Time")(sec=t // 10**9, nanosec=t % 10**9)
        header = self._type("std_msgs/msg/Header")
        self._seq += 1
        if "seq" in header.__dataclass_fields__:
            return header(seq=self._seq, stamp=stamp, frame_id=_FRAME_ID)
        return header(stamp=stamp, frame_id=_FRAME_ID)

    def _string(self, text: str) -> Any:
        return self._type(STRING)(data=text)

    def _image(self, t: int, pixels: np.ndarray, encoding: str) -> Any:
        h, w = pixels.shape[:2]
        data = np.ascontiguousarray(pixels).view(np.uint8).reshape(-1)
        return self._type(IMAGE)(
            header=self._header(t),
            height=h,
            width=w,
            encoding=encoding,
            is_bigendian=0,
            step=data.size // h,
            data=data,
        )

    def _look(self, env: TabletopEnv, t: int) -> list[Message]:
        frame = env.sensed_frame
        if frame is None:
            raise InputError("the recorder needs a world that has been reset")
        return [
            ("image", t, self._image(t, frame.rgb, "rgb8")),
            ("depth", t, self._image(t, frame.depth.astype("<f4"), "32FC1")),
        ]

    def _write(self, messages: list[Message]) -> None:
        for key, t, msg in sorted(messages, key=lambda m: m[1]):
            connection = self._connections[key]
            if self.version == 1:
                data = self.store.serialize_ros1(msg, connection.msgtype)
            else:
                data = self.store.serialize_cdr(msg, connection.msgtype)
            self._writer.write(connection, t, data)

    # ------------------------------------------------------------------ the session
    def act(self, env: TabletopEnv, action: np.ndarray, episode: int) -> tuple[Any, ...]:
        """``env.step(action)`` in episode ``episode`` (from 0), its world side recorded: the
        step and episode events, the target, the joint states, the truth, the next look."""
        if self._pending is not None:
            raise InputError("the recorder's previous step has not been answered (heard)")
        box = None if env.holding is not None else env.candidate_boxes[int(action[0])]
        result = env.step(np.asarray(action, dtype=np.int64))
        info = result[4]
        t = self._clock
        uint32 = self._type("std_msgs/msg/UInt32")
        messages: list[Message] = []
        if episode != self._episode:
            messages.append(("episode", t, uint32(data=episode + 1)))
            self._episode = episode
        messages.append(("step", t, uint32(data=self._steps)))
        self._steps += 1
        if box is not None:
            r0, c0, r1, c1 = box
            roi = self._type(ROI)(
                x_offset=c0, y_offset=r0, height=r1 - r0, width=c1 - c0, do_rectify=False
            )
            messages.append(("target", t, roi))
        messages.append(("command", t, self._string(info["motion"])))  # the program run
        for key in ("object_id", "motion"):
            messages.append((key, t, self._string(info[key])))
        messages.append(("object", t, self._string(info["category"])))
        dt = _ns(1.0 / self.rate)
        joint_state = self._type(JOINT_STATE)
        for i, q in enumerate(info["trajectory"]):
            at = t + i * dt
            msg = joint_state(
                header=self._header(at),
                name=list(JOINTS),
                position=np.asarray(q, dtype=np.float64),
                velocity=np.zeros(0),
                effort=np.zeros(0),
            )
            messages.append(("joints", at, msg))
        end = t + max(len(info["trajectory"]) - 1, 0) * dt
        assert env.sensed_frame is not None
        self._pending = (messages, end, env.sensed_frame)
        return result

    def heard(self, reward: float, utterances: Sequence[str]) -> None:
        """The partner's side of the step :meth:`act` did: its reward and utterances; the
        step is written."""
        if self._pending is None:
            raise InputError("the recorder has no step to answer; call act first")
        messages, end, frame = self._pending
        answer = end + _ns(ANSWER_S)
        messages.append(("reward", answer, self._type("std_msgs/msg/Float64")(data=float(reward))))
        messages.append(("reward_sign", answer, self._string(reward_sign(float(reward)))))
        for j, text in enumerate(utterances):
            messages.append(("speech", answer + j * _ns(0.1), self._string(text)))
        look = end + _ns(LOOK_S)
        messages.append(("image", look, self._image(look, frame.rgb, "rgb8")))
        messages.append(("depth", look, self._image(look, frame.depth.astype("<f4"), "32FC1")))
        self._write(messages)
        self._clock = end + _ns(NEXT_S)
        self._pending = None

    def world(self, env: TabletopEnv, episode: int) -> RecordedWorld:
        """``env`` for :func:`~cogarch.tabletop.experiment.protocol.run_episode`: its steps
        are recorded with the simulated partner's reward and utterances."""
        return RecordedWorld(self, env, episode)

    def close(self) -> Path:
        """Finish the bag and give it its name; returns the path."""
        self._writer.close()
        os.replace(self._tmp / self.path.name, self.path)
        shutil.rmtree(self._tmp, ignore_errors=True)
        return self.path

    def abort(self) -> None:
        """Drop the recording (a run that failed)."""
        shutil.rmtree(self._tmp, ignore_errors=True)


class RecordedWorld:
    """A world whose steps a :class:`BagRecorder` records, with the partner the world holds."""

    def __init__(self, recorder: BagRecorder, env: TabletopEnv, episode: int) -> None:
        self.recorder, self.env, self.episode = recorder, env, episode

    def step(self, action: np.ndarray) -> tuple[Any, ...]:
        result = self.recorder.act(self.env, action, self.episode)
        self.recorder.heard(float(result[1]), tuple(result[4]["utterances"]))
        return result
