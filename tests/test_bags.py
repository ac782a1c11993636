"""Record → import-bag → learn, end to end: a teaching session of two 3-step episodes recorded
as a ROS 1 bag imports as the dataset ``cogarch teach --export`` writes for it (the codebook
fixed to the session's), and learns the same Table 1; the example bags of examples/bags (ROS 1
and ROS 2, recorded by ``cogarch experiment --record-bag``) import alike through the command
line and learn; the experiment's loop records as the robot sensed."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from cogarch.agent import AgentConfig, IntegratedModel
from cogarch.data import read_dataset
from cogarch.data.learn import learn
from cogarch.errors import InputError
from cogarch.tabletop.agent import AGENT
from cogarch.tabletop.bags.importer import AGENT_FILE, import_bags
from cogarch.tabletop.bags.write import BagRecorder
from cogarch.tabletop.experiment.protocol import make_world, run_episode, sensed_config
from cogarch.tabletop.teach.export import export_session
from cogarch.tabletop.teach.session import Session
from cogarch.tabletop.world.features import FeatureExtractor
from cogarch.tabletop.world.recognizer import VOCABULARY
from test_cli import invoke

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "bags"
MAPPING = EXAMPLES / "sim.toml"
STEPS = 3


@dataclass(frozen=True)
class Recorded:
    run: Path
    bag: Path
    extractor: FeatureExtractor


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Recorded:
    root = tmp_path_factory.mktemp("bags")
    bag = root / "session.bag"
    session = Session.start(root / "run", {"steps_per_episode": STEPS, "seed": 3}, record_bag=bag)
    try:
        for i in range(2 * STEPS):
            reward = 1 if session.pending.motion in ("grasp", "shake") else -(i % 2)
            session.answer(reward, [["ii ne", "Bōru wo nigitta"], [], ["dame desu robot"]][i % 3])
        extractor = session.env.extractor
    finally:
        session.close()
    return Recorded(root / "run", bag, extractor)


def test_the_recorded_session_imports_as_its_export(recorded: Recorded, tmp_path: Path) -> None:
    exported, imported = tmp_path / "exported", tmp_path / "imported"
    export_session(recorded.run, exported)
    import_bags([recorded.bag], MAPPING, imported, extractor=recorded.extractor)
    a, b = read_dataset(exported), read_dataset(imported)
    assert a.n_rows == b.n_rows == 2 * STEPS
    assert a.dims == b.dims
    for modality, rows in a.observations.items():
        assert np.array_equal(rows, b.observations[modality]), modality
    assert b.utterances == a.utterances
    assert b.episodes.tolist() == a.episodes.tolist() == [1] * STEPS + [2] * STEPS
    assert b.labels == a.labels
    for name in ("labels.csv", "utterances.txt", "episodes.txt", "vision.txt", "motion.txt"):
        assert (imported / name).read_text() == (exported / name).read_text(), name
    agent = AgentConfig.from_dict(json.loads((imported / AGENT_FILE).read_text()))
    assert agent == AgentConfig.from_dict(json.loads((exported / AGENT_FILE).read_text()))
    table1 = {}
    for name, data in (("exported", exported), ("imported", imported)):
        results = learn(data, exported / AGENT_FILE, tmp_path / f"learnt_{name}", seed=0)
        table1[name] = results["concept_accuracy"]
    assert set(table1["imported"]) == {"object", "motion", "reward"}
    for concept, accuracy in table1["exported"].items():
        assert abs(table1["imported"][concept] - accuracy) <= 0.02, concept


def test_the_codebook_is_learnt_on_the_bags_own_images(recorded: Recorded, tmp_path) -> None:
    export_session(recorded.run, tmp_path / "exported")
    exported = read_dataset(tmp_path / "exported")
    first = import_bags([recorded.bag], MAPPING, tmp_path / "first").dataset
    again = import_bags([recorded.bag], MAPPING, tmp_path / "again").dataset
    assert np.array_equal(first.observations["vision"], again.observations["vision"])  # seeded
    assert first.observations["vision"].shape == exported.observations["vision"].shape
    assert not np.array_equal(first.observations["vision"], exported.observations["vision"])
    for modality in ("motion", "reward"):  # only the codebook differs
        assert np.array_equal(first.observations[modality], exported.observations[modality])
    # A motion acts on the toy held, so its row is the pick-up's, as in the simulated world.
    motions = first.labels["motion"]
    for i in range(1, first.n_rows):
        if motions[i] in ("grasp", "shake", "clean_up"):
            assert np.array_equal(
                first.observations["vision"][i], first.observations["vision"][i - 1]
            )


def test_recording_starts_with_the_session(tmp_path: Path, recorded: Recorded) -> None:
    with pytest.raises(InputError, match="not with --resume"):
        Session.start(recorded.run, resume=True, record_bag=tmp_path / "again.bag")


def test_the_example_bags_import_alike_and_learn(tmp_path: Path) -> None:
    sizes = sum(f.stat().st_size for f in EXAMPLES.rglob("*") if f.is_file())
    assert sizes < 5 * 2**20
    readme = (EXAMPLES / "README.md").read_text(encoding="utf-8")
    made = {}
    for bag in ("sim.bag", "sim_ros2"):
        out = tmp_path / bag
        done = invoke("import-bag", EXAMPLES / bag, "--map", MAPPING, "--out", out)
        assert done.returncode == 0, done.stderr
        assert f"dataset {out}: 8 rows in 2 episodes" in done.stdout
        shown = done.stdout.strip().replace(str(out), "data")
        assert f"\n    {shown}\n" in readme, shown  # what the README says it prints
        made[bag] = read_dataset(out)
    ros1, ros2 = made.values()
    for modality, rows in ros1.observations.items():
        assert np.array_equal(rows, ros2.observations[modality])
    assert ros1.utterances == ros2.utterances and ros1.labels == ros2.labels
    data = tmp_path / "sim.bag"
    done = invoke("learn", "--data", data, "--config", data / AGENT_FILE, "--out", tmp_path / "r")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("accuracy object ")
    assert f"\n    {done.stdout.splitlines()[0]}\n" in readme  # what `cogarch learn` prints


def test_the_import_benchmark_runs_faster_than_real_time() -> None:
    done = subprocess.run(
        [
            sys.executable,
            str(EXAMPLES.parents[1] / "benchmarks" / "import_bag.py"),
            "--repeats",
            "1",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    figures = json.loads(done.stdout.strip().splitlines()[-1])["bags"]
    assert set(figures) == {"sim.bag", "sim_ros2"}
    for f in figures.values():
        assert f["rows"] == 8 and f["real_time_s"] > 50
        assert f["times_real_time_cpu"] >= 10  # wall-clock depends on the machine's load


def test_an_experiments_episodes_import_as_the_robot_sensed_them(tmp_path: Path) -> None:
    """The protocol's loop (run_episode) on a recorded world: the bag's rows are the episodes'
    observations and what the robot heard, row for row."""
    env = make_world(1)
    try:
        agent = sensed_config(AGENT, env)
        model = IntegratedModel(VOCABULARY, agent, random_state=1)
        obs, _ = env.reset(seed=1)
        recorder = BagRecorder(tmp_path / "run", env, agent)  # a ROS 2 bag directory
        logs = []
        for episode in range(2):
            log, obs = run_episode(recorder.world(env, episode), model, 3, obs)
            logs.append(log)
        recorder.close()
    finally:
        env.close()
    data = import_bags([tmp_path / "run"], MAPPING, tmp_path / "data", extractor=env.extractor)
    dataset = data.dataset
    for modality, rows in dataset.observations.items():
        expected = np.concatenate([log.episode.observations[modality] for log in logs])
        assert np.array_equal(rows, expected), modality
    heard = [tuple(u) for log in logs for u in log.episode.utterances]
    assert dataset.utterances == heard
    assert dataset.labels["motion"] == [m for log in logs for m in log.truth["motion"]]
    assert AgentConfig.from_dict(data.agent) == agent
