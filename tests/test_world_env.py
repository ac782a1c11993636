"""TabletopEnv: Gymnasium API, observation layout, action rules, rewards and desk protocol."""

import dataclasses
from collections.abc import Iterator

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from cogarch.errors import ConfigError
from cogarch.tabletop import world
from cogarch.tabletop.names import MOTIONS, REWARD_SIGNS
from cogarch.tabletop.world.env import TabletopEnv
from cogarch.tabletop.world.lexicon import SLOTS, toy_attributes
from cogarch.tabletop.world.objects import toy
from cogarch.tabletop.world.partner import RIGHT_MOTION
from cogarch.tabletop.world.partner_config import PartnerConfig

PICK, GRASP, SHAKE, CLEAN = (MOTIONS.index(m) for m in ("pick_up", "grasp", "shake", "clean_up"))


@pytest.fixture(scope="module")
def env() -> Iterator[TabletopEnv]:
    e = TabletopEnv(
        random_state=0, render_mode="rgb_array", partner=PartnerConfig(silence_probability=0.0)
    )
    yield e
    e.close()


def act(index: int, motion: int) -> np.ndarray:
    return np.array([index, motion])


def test_exports() -> None:
    assert world.TabletopEnv is TabletopEnv
    assert callable(world.Partner) and callable(world.parse) and callable(world.table2_sentences)
    assert world.PartnerConfig is PartnerConfig


def test_passes_the_gymnasium_checker(env: TabletopEnv) -> None:
    check_env(env, skip_render_check=True)


def test_observation_layout(env: TabletopEnv) -> None:
    obs, info = env.reset(seed=0)
    d = env.feature_dim
    assert d == env.extractor.dim == 48 + 256 + 27
    assert obs["candidates"].shape == (8, d) and obs["candidates"].dtype == np.int64
    assert obs["mask"].tolist() == [1] * 8
    assert obs["held"].shape == (d,) and not obs["held"].any() and obs["holding"] == 0
    assert env.observation_space.contains(obs)
    assert info["group"] == "data1" and sorted(info["candidate_ids"]) == sorted(env.scene.on_desk())
    frame = env.render()
    assert frame is not None and frame.shape == (240, 320, 3)


def test_fragments_beyond_a_full_desk_are_left_out(env: TabletopEnv, monkeypatch) -> None:
    """A toy split by occlusion into two regions gives nine on a full desk: the smallest goes."""
    whole, info = env.reset(seed=5)
    segment = env.segmenter.segment

    def split(frame):
        regions = segment(frame)
        piece = regions[3]
        mask = np.zeros_like(piece.mask)
        rows, cols = np.nonzero(piece.mask)
        mask[rows[:20], cols[:20]] = True  # a sliver of the fourth toy
        fragment = dataclasses.replace(piece, mask=mask)
        return [*regions[:3], fragment, *regions[3:]]

    monkeypatch.setattr(env.segmenter, "segment", split)
    split_obs, split_info = env.reset(seed=5)
    assert split_info["candidate_ids"] == info["candidate_ids"]
    np.testing.assert_array_equal(split_obs["candidates"], whole["candidates"])


def test_seeded_reset_is_reproducible(env: TabletopEnv) -> None:
    a, info_a = env.reset(seed=42, options={"group": "test"})
    b, info_b = env.reset(seed=42, options={"group": "test"})
    assert info_a == info_b and info_a["group"] == "test"
    assert all(np.array_equal(a[k], b[k]) for k in a)
    c, info_c = env.reset(seed=43, options={"group": "test"})
    assert info_c["candidate_ids"] != info_a["candidate_ids"] or not np.array_equal(
        a["candidates"], c["candidates"]
    )


def test_a_cycle_rewards_the_right_motion(env: TabletopEnv) -> None:
    obs, info = env.reset(seed=1)
    index = 3
    target = info["candidate_ids"][index]
    category = toy(target).category
    # Not holding: the motion index is ignored, the robot picks the candidate up.
    obs, reward, terminated, truncated, info = env.step(act(index, SHAKE))
    assert (info["motion"], info["object_id"], info["category"]) == ("pick_up", target, category)
    assert reward == 0.0 and info["reward_sign"] == "zero" and info["spoken"]
    said = {a for s in info["spoken"] for a in SLOTS["ATTR"] if f" {a} " in f" {s} "}
    assert said <= set(toy_attributes(toy(target)))  # the partner speaks of the held toy
    assert obs["holding"] == 1 and obs["mask"].sum() == 7
    held = obs["held"]
    assert held.sum() > 0 and not terminated and not truncated
    # Holding: the candidate index is ignored; pick-up does nothing, the partner is silent.
    obs, reward, *_, info = env.step(act(7, PICK))
    assert info["motion"] == "pick_up" and reward == 0.0 and info["utterances"] == ()
    assert env.holding == target and np.array_equal(obs["held"], held)
    right = MOTIONS.index(RIGHT_MOTION[category])
    obs, reward, *_, info = env.step(act(0, right))
    assert reward == 1.0 and info["reward_sign"] == "positive" and info["motion"] == MOTIONS[right]
    obs, reward, *_, info = env.step(act(0, right))
    assert reward == 0.0  # a repeat pays nothing
    obs, reward, *_, info = env.step(act(0, CLEAN))
    assert reward == 1.0 and info["object_id"] == target
    assert obs["holding"] == 0 and not obs["held"].any() and obs["mask"].sum() == 7
    assert target not in info["candidate_ids"] and env.scene.place(target) == "box"
    assert set(info) >= {"reward_sign", "utterances", "object_id", "category", "motion"}
    assert info["reward_sign"] in REWARD_SIGNS


def test_wrong_motion_is_punished(env: TabletopEnv) -> None:
    _, info = env.reset(seed=2)
    index = next(i for i, o in enumerate(info["candidate_ids"]) if toy(o).category == "maraca")
    env.step(act(index, PICK))
    _, reward, *_, info = env.step(act(0, GRASP))
    assert reward == -1.0 and info["reward_sign"] == "negative"


def test_invalid_actions_are_clear_errors(env: TabletopEnv) -> None:
    fresh = TabletopEnv(extractor=env.extractor)
    with pytest.raises(ValueError, match="call reset"):
        fresh.step(act(0, PICK))
    fresh.close()
    env.reset(seed=3)
    for bad, message in [
        (np.array([8, 0]), r"candidate index 8 is out of range \[0, 8\)"),
        (np.array([0, 4]), r"motion index 4 is out of range"),
        (np.array([-1, 0]), "out of range"),
        (np.array([0, 1, 2]), "two integers"),
        (np.array([0.5, 1.0]), "two integers"),
    ]:
        with pytest.raises(ValueError, match=message):
            env.step(bad)
    env.step(act(0, PICK))
    env.step(act(0, CLEAN))  # 7 toys left on the desk
    with pytest.raises(ValueError, match="candidate index 7 is out of range: 7 candidates"):
        env.step(act(7, PICK))
    with pytest.raises(ValueError, match="unknown group 'train'"):
        env.reset(options={"group": "train"})
    with pytest.raises(ValueError, match="max_candidates"):
        TabletopEnv(max_candidates=4, extractor=env.extractor)


def test_desk_protocol_alternates_learning_groups(env: TabletopEnv) -> None:
    obs, info = env.reset(seed=4, options={"group": "data1"})
    for n in range(8):
        assert info["group"] == "data1" and obs["mask"].sum() == 8 - n
        env.step(act(0, PICK))
        obs, _, _, _, info = env.step(act(0, CLEAN))
    assert info["group"] == "data2" and obs["mask"].sum() == 8
    assert sorted(toy(i).group for i in info["candidate_ids"]) == ["data2"] * 8
    env.reset(seed=5, options={"group": "test"})
    for _ in range(8):
        env.step(act(0, PICK))
        obs, _, _, _, info = env.step(act(0, CLEAN))
    assert info["group"] == "test" and obs["mask"].sum() == 8


def test_observe_object_renders_it_alone(env: TabletopEnv) -> None:
    env.reset(seed=6)
    before = {i: env.scene.pose(i)[0].tolist() for i in env.scene.on_desk()}
    features = env.observe_object("spray_can_6")
    assert features.shape == (env.feature_dim,) and features.dtype == np.int64
    assert features.sum() > 0 and np.array_equal(features, env.observe_object("spray_can_6"))
    assert env.scene.place("spray_can_6") == "storage"
    assert {i: env.scene.pose(i)[0].tolist() for i in env.scene.on_desk()} == before
    env.step(act(0, PICK))
    with pytest.raises(ValueError, match="in the hand"):
        env.observe_object(env.holding or "")


def test_an_unchanged_desk_is_seen_anew_without_a_render(env: TabletopEnv, monkeypatch) -> None:
    """Only a changed desk is rendered; grasp and clean-up show the last render from a new
    jittered view, with that render's candidates and features (docs/world.md)."""
    renders = []
    render_view = env.scene.camera.render_view

    def counted(view, segmentation=False):
        renders.append(view)
        return render_view(view, segmentation)

    monkeypatch.setattr(env.scene.camera, "render_view", counted)
    env.reset(seed=3)
    assert len(renders) == 1
    after_pick, *_ = env.step(act(0, PICK))
    picked = env.render()
    assert len(renders) == 2
    for motion in (GRASP, CLEAN):
        obs, *_ = env.step(act(0, motion))
        assert len(renders) == 2
        np.testing.assert_array_equal(obs["candidates"], after_pick["candidates"])
        frame = env.render()
        assert frame is not None and not np.array_equal(frame, picked)
    env.step(act(0, PICK))
    assert len(renders) == 3


def test_the_image_of_an_unchanged_desk_is_made_only_when_asked_for(
    env: TabletopEnv, monkeypatch
) -> None:
    """A look at an unchanged desk draws its view at once but makes its image (the last render
    re-jittered to that view) only at the first ``env.frame`` after it, once."""
    made = []
    rejitter = env.scene.camera.rejitter

    def counted(frame, view):
        made.append(view)
        return rejitter(frame, view)

    monkeypatch.setattr(env.scene.camera, "rejitter", counted)
    env.reset(seed=4)
    env.step(act(0, PICK))
    env.step(act(0, GRASP))
    env.step(act(0, GRASP))
    assert made == []
    frame = env.frame
    assert frame is not None and env.frame is frame and len(made) == 1
    render = env.sensed_frame
    assert render is not None and frame.view != render.view
    expected = rejitter(render, frame.view)
    np.testing.assert_array_equal(frame.rgb, expected.rgb)
    np.testing.assert_array_equal(env.render(), expected.rgb)


def test_an_unknown_sensor_fails_before_the_world_is_built(monkeypatch) -> None:
    def no_scene(*args, **kwargs):
        raise AssertionError("the world was built")

    monkeypatch.setattr("cogarch.tabletop.world.env.Scene", no_scene)
    with pytest.raises(ConfigError, match="no sensor for modality 'sonar'"):
        TabletopEnv(random_state=0, sensors=("vision", "sonar"))
