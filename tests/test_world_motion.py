"""The motion modality is what the arm did: its recorded trajectory, as a joint histogram."""

from collections.abc import Iterator

import numpy as np
import pytest

from cogarch.concepts import MLDA
from cogarch.errors import ConfigError, InputError
from cogarch.matching import hungarian_accuracy
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.experiment.protocol import sensed_config
from cogarch.tabletop.names import MOTIONS
from cogarch.tabletop.world.arm import CONFIGURATION_RANGE, Execution, execute
from cogarch.tabletop.world.env import TabletopEnv
from cogarch.tabletop.world.features import BovwColourExtractor
from cogarch.tabletop.world.objects import toy
from cogarch.tabletop.world.partner import RIGHT_MOTION
from cogarch.tabletop.world.perception import TabletopSegmenter
from cogarch.tabletop.world.scene import Scene
from cogarch.tabletop.world.sensors import JointHistogramSensor, registered_sensors

PICK, GRASP, SHAKE, CLEAN = range(4)


@pytest.fixture(scope="module")
def env(scene: Scene, segmenter: TabletopSegmenter) -> Iterator[TabletopEnv]:
    """An environment with a tiny feature codebook (the features are not under test here)."""
    scene.lay_out("data1", np.random.default_rng(0))
    crops = [c.crop for c in segmenter.segment(scene.render())]
    extractor = BovwColourExtractor(n_words=4, n_relief_words=4, random_state=0).fit(crops)
    e = TabletopEnv(extractor=extractor, sensors=("vision", "motion", "motion_onehot", "reward"))
    yield e
    e.close()


def likeliest(row: np.ndarray, nominal: np.ndarray) -> str:
    """The motion whose (smoothed) nominal histogram makes ``row`` most likely."""
    q = (nominal + 0.5) / (nominal + 0.5).sum(axis=1, keepdims=True)
    return MOTIONS[int(np.argmax(np.log(q) @ row))]


def test_execute_times_the_path_at_the_arm_speeds() -> None:
    start = np.zeros(8)
    turned = start.copy()
    turned[0] = 0.5  # joint 0 turns half a radian: 0.5 s at 1 rad/s
    closed = turned.copy()
    closed[7] = 0.06  # then the fingers move by 0.06: 0.6 s at 0.1 rad/s
    recording = execute([start, turned, turned, closed], Execution())  # a repeat takes no time
    assert recording.shape == (23, 8)  # 1.1 s at 20 Hz: 0, 0.05, ..., 1.05, then the end
    assert np.array_equal(recording[0], start) and np.array_equal(recording[-1], closed)
    np.testing.assert_allclose(recording[:11, 0], np.linspace(0.0, 0.5, 11))
    assert np.all(recording[10:, 0] == 0.5) and np.all(np.diff(recording[:, 7]) >= 0.0)
    assert execute([start], Execution()).shape == (0, 8)  # no motion, no recording
    assert execute([start, start], Execution()).shape == (0, 8)


def test_execution_noise_is_seeded_smooth_and_scaled() -> None:
    path = [np.zeros(8), np.r_[np.full(7, 2.0), 0.3], np.r_[np.zeros(7), 0.0]]
    execution = Execution(speed_jitter=0.0)  # the tracking error alone: same sample times
    nominal = execute(path, execution)
    a = execute(path, execution, np.random.default_rng(0))
    assert np.array_equal(a, execute(path, execution, np.random.default_rng(0)))
    assert not np.array_equal(a, execute(path, execution, np.random.default_rng(1)))
    error = a - nominal
    assert 0.01 < error[:, :7].std() < 0.03  # noise = 0.02 rad on the joints
    ratio = error[:, 7].std() / error[:, :7].std()
    assert 0.05 < ratio < 0.15  # the fingers: scaled by their speed, 0.1 of the joints'
    lag = np.corrcoef(error[:-1, 0], error[1:, 0])[0, 1]
    assert lag > 0.8  # smooth, as a tracking error is
    low, high = (np.asarray(r) for r in CONFIGURATION_RANGE)
    assert np.all(a >= low) and np.all(a <= high)
    timed = Execution(noise=0.0)  # speed jitter alone: the same path, another duration
    lengths = {len(execute(path, timed, np.random.default_rng(s))) for s in range(5)}
    assert len(lengths) > 1
    with pytest.raises(InputError, match="rate must be positive"):
        Execution(rate=0.0)
    with pytest.raises(InputError, match="noise must be >= 0"):
        Execution(noise=-0.1)
    with pytest.raises(InputError, match="a path is"):
        execute(np.zeros((3, 7)), Execution())


def test_joint_histogram_rows() -> None:
    sensor = JointHistogramSensor(Execution(), {})
    assert sensor.dim == 8 * (12 + 5)
    rest = np.tile(np.r_[np.zeros(7), 0.06], (10, 1))
    row = sensor.histogram(rest)
    assert row.sum() == sensor.counts == 160
    parts = row.reshape(8, 17)
    assert np.all(parts[:, :12].sum(axis=1) == 10) and np.all(parts[:, 12:].sum(axis=1) == 10)
    assert np.all(parts[:, 12 + 2] == 10)  # standing still: the middle velocity bin
    moving = rest.copy()
    moving[:, 0] = np.arange(10) / 20.0  # joint 0 at its full speed, 1 rad/s
    assert sensor.histogram(moving).reshape(8, 17)[0, 12 + 4] == 10  # fast, positive
    assert not sensor.histogram(np.zeros((0, 8))).any()  # no motion, no counts
    with pytest.raises(InputError, match="trajectory"):
        sensor.histogram(rest[:1])


def test_motion_rows_come_from_what_the_arm_did(env: TabletopEnv) -> None:
    nominal = env.sensors["motion"].label_rows
    _, info = env.reset(seed=3)
    index = next(
        i for i, o in enumerate(info["candidate_ids"]) if RIGHT_MOTION[toy(o).category] == "grasp"
    )
    rows = {}
    for motion in (PICK, PICK, GRASP, GRASP, SHAKE, CLEAN):
        *_, info = env.step(np.array([index, motion]))
        row = info["observations"]["motion"]
        one_hot = info["observations"]["motion_onehot"]
        assert one_hot.tolist() == np.eye(4)[MOTIONS.index(info["motion"])].tolist()
        if info["motion"] == "pick_up" and info["was_holding"]:
            assert not row.any()  # pick-up while holding does nothing: no motion sensed
            continue
        assert row.sum() == 160 and likeliest(row, nominal) == info["motion"]
        rows.setdefault(info["motion"], []).append(row)
    first, second = rows["grasp"]
    assert not np.array_equal(first, second)  # every execution is noisy in its own way


def test_the_repertoire_reaches_the_agent(env: TabletopEnv) -> None:
    assert {"motion", "motion_onehot"} <= set(registered_sensors())
    rows = env.label_rows()
    assert list(rows) == ["motion"]  # the one-hot sensors need no rows
    labels, nominal = rows["motion"]
    assert labels == MOTIONS and nominal.shape == (4, env.sensors["motion"].dim)
    assert np.all(nominal.sum(axis=1) == 160) and len({r.tobytes() for r in nominal}) == 4
    config = sensed_config(AGENT, env)
    assert np.array_equal(np.asarray(config.label_rows["motion"]), nominal)
    labels = {**AGENT.labels, "motion": ["a", "b", "c", "d"]}
    renamed = AGENT.with_changes({"labels": labels, "action": {"take_motion": "a"}})
    with pytest.raises(ConfigError, match="labels.motion: the world's motion sensor"):
        sensed_config(renamed, env)


def test_auto_categories_find_the_motions_in_the_executed_rows(env: TabletopEnv) -> None:
    """The executed motions share about half of their histograms (the joints each leaves
    still): an MLDA with ``n_categories = "auto"`` on these rows alone finds the motions, but
    may keep grasp and shake (histogram intersection 0.74) in one category. Seated greedily one
    row after another, every row joined the first category (accuracy 0.3)."""
    rng = np.random.default_rng(3)
    obs, _ = env.reset(seed=3)
    rows, truth = [], []
    while len(rows) < 60:
        index = int(rng.integers(max(1, int(obs["mask"].sum()))))
        obs, _, _, _, info = env.step(np.array([index, int(rng.integers(len(MOTIONS)))]))
        if info["observations"]["motion"].any():
            rows.append(info["observations"]["motion"])
            truth.append(info["motion"])
    model = MLDA("auto", weights=[100.0], n_iter=30, n_init=4, random_state=3)
    model.fit([np.stack(rows)])
    assert abs(model.n_categories_in_use_ - len(MOTIONS)) <= 1
    assert hungarian_accuracy(truth, model.theta_.argmax(axis=1)) >= 0.7
