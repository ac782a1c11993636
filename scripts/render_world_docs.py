"""Render the world's documentation figures and measure how far apart its categories are.

Writes ``docs/world_scene.png`` (the room seen from the side, the head camera's colour image
with the detected candidates, and their height map above the fitted table plane) and
``docs/world_crops.png`` (a crop of every toy, colour and relief, by category), and prints, as
JSON, for a few seeds:

- vision: the nearest-centroid accuracy of the default features on test crops, the ratio of the
  mean distance between crops of one category to that between crops of two categories, and the
  accuracy of an unsupervised 4-category MLDA on the training crops' features alone (no words;
  best label permutation), a preview of what the object concept can get from vision;
- motion: over the steps of a random policy, the share of executed motions whose histogram is
  likeliest under their own nominal histogram (the robot's repertoire), the same distance ratio
  between motions, and an unsupervised 4-category MLDA on the motion rows alone.

    python scripts/render_world_docs.py [--out docs] [--seeds 5] [--steps 150]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pybullet as p  # noqa: E402

from cogarch.concepts import MLDA  # noqa: E402
from cogarch.matching import hungarian_accuracy  # noqa: E402
from cogarch.tabletop.names import CATEGORIES, MOTIONS  # noqa: E402
from cogarch.tabletop.world import CATALOGUE, Scene, TabletopEnv, TabletopSegmenter  # noqa: E402
from cogarch.tabletop.world.arm import Pose  # noqa: E402
from cogarch.tabletop.world.camera import Camera, CameraConfig  # noqa: E402
from cogarch.tabletop.world.dataset import render_crops  # noqa: E402
from cogarch.tabletop.world.env import fit_default_extractor  # noqa: E402
from cogarch.tabletop.world.features import FeatureExtractor  # noqa: E402
from cogarch.tabletop.world.scene import TABLE_TOP  # noqa: E402
from cogarch.tabletop.world.separability import distance_ratio, nearest_centroid_accuracy  # noqa: E402


def vision_figures(
    extractor: FeatureExtractor, scene: Scene, segmenter: TabletopSegmenter, seed: int
) -> dict[str, float]:
    """Nearest-centroid accuracy on test crops (centroids of data1 + data2 crops), the
    within / between category distance ratio of all crops, and unsupervised MLDA accuracy on the
    data1 + data2 crops."""
    rng = np.random.default_rng(seed)
    train = render_crops(scene, segmenter, ("data1", "data2"), 4, rng)
    test = render_crops(scene, segmenter, ("test",), 5, rng)
    xa, xb = extractor.transform(train.crops), extractor.transform(test.crops)
    mlda = MLDA(len(CATEGORIES), weights=[1000], n_iter=100, random_state=seed).fit([xa])
    return {
        "nearest_centroid": nearest_centroid_accuracy(xa, train.categories, xb, test.categories),
        "distance_ratio": distance_ratio(np.vstack([xa, xb]), train.categories + test.categories),
        "mlda": hungarian_accuracy(train.categories, mlda.theta_.argmax(axis=1)),
    }


def motion_figures(env: TabletopEnv, seed: int, steps: int) -> dict[str, float]:
    """Over ``steps`` steps of a random policy: the share of executed motions (not the
    pick-ups while holding, which sense no motion) likeliest under their own nominal histogram,
    their within / between motion distance ratio, and unsupervised MLDA accuracy on every
    motion row (a pick-up while holding counts as a pick-up, as in Table 1)."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    rows, truth = [], []
    for _ in range(steps):
        index = int(rng.integers(max(1, int(obs["mask"].sum()))))
        obs, _, _, _, info = env.step(np.array([index, int(rng.integers(len(MOTIONS)))]))
        rows.append(info["observations"]["motion"])
        truth.append(info["motion"])
    x, done = np.stack(rows), np.array([row.any() for row in rows])
    nominal = env.sensors["motion"].label_rows + 0.5
    likeliest = np.argmax(x @ np.log(nominal / nominal.sum(axis=1, keepdims=True)).T, axis=1)
    executed = [t for t, d in zip(truth, done, strict=True) if d]
    mlda = MLDA(len(MOTIONS), weights=[100], n_iter=100, random_state=seed).fit([x])
    return {
        "nominal_likeliest": float(np.mean(np.array(MOTIONS)[likeliest[done]] == executed)),
        "distance_ratio": distance_ratio(x[done], executed),
        "mlda": hungarian_accuracy(truth, mlda.theta_.argmax(axis=1)),
        "no_motion_share": float(1.0 - done.mean()),
    }


def scene_figure(scene: Scene, segmenter: TabletopSegmenter, path: Path) -> None:
    """Side view of the room (a maraca being shaken), head camera image, height map."""
    scene.lay_out("data1", np.random.default_rng(0))
    frame = scene.render()
    candidates = segmenter.segment(frame)
    points = scene.camera.back_project(frame.depth)
    height = np.where(frame.depth < 0.999 * scene.camera.config.far, points[..., 2] - TABLE_TOP, 0)
    maraca = next(i for i in scene.on_desk() if i.startswith("maraca"))
    scene.pick_up(maraca)
    scene.arm.move([Pose((0.2, -0.45, TABLE_TOP + 0.45), 0.5)])
    floor = p.loadURDF("plane.urdf", physicsClientId=scene.client)  # decoration for the figure
    side = CameraConfig(
        width=720, height=540, eye=(2.3, 1.1, 2.1), target=(0.0, -0.4, 0.85), fov=45, far=8.0
    )
    room = Camera(side, scene.client).render().rgb
    p.removeBody(floor, physicsClientId=scene.client)

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), gridspec_kw={"width_ratios": [4, 4, 4]})
    axes[0].imshow(room)
    axes[0].set_title("the room: KUKA iiwa (scaled 1.3), desk with data1, box")
    axes[1].imshow(frame.rgb)
    for k, c in enumerate(candidates):
        r0, c0, r1, c1 = c.bbox
        axes[1].add_patch(plt.Rectangle((c0, r0), c1 - c0, r1 - r0, fill=False, ec="lime", lw=1))
        axes[1].text(c0, r0 - 2, str(k), color="lime", fontsize=8)
    axes[1].set_title(f"head camera RGB {frame.rgb.shape[1]}x{frame.rgb.shape[0]}, candidates")
    regions = np.zeros(frame.depth.shape)
    for k, c in enumerate(candidates):
        regions[c.mask] = k + 1
    axes[2].imshow(np.clip(height, 0, 0.25), cmap="viridis")
    axes[2].contour(regions > 0, levels=[0.5], colors="white", linewidths=0.6)
    axes[2].set_title("height above the fitted table plane (0-25 cm), regions")
    for ax in axes:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    scene.clean_up()


def crops_figure(scene: Scene, segmenter: TabletopSegmenter, path: Path) -> None:
    """One crop per toy (colour above, relief below), a row pair per category."""
    rng = np.random.default_rng(1)
    shots = render_crops(scene, segmenter, ("data1", "data2", "test"), 1, rng)
    crop_of = dict(zip(shots.object_ids, shots.crops, strict=True))
    fig, axes = plt.subplots(8, 6, figsize=(9, 12.5))
    for row, category in enumerate(CATEGORIES):
        toys = [t for t in CATALOGUE if t.category == category]
        for col, t in enumerate(toys):
            crop = crop_of[t.id]
            top, bottom = axes[2 * row, col], axes[2 * row + 1, col]
            top.imshow(crop.rgb)
            top.set_title(f"{t.id} ({t.group})\n{t.shape}, {t.detail}", fontsize=7)
            bottom.imshow(np.clip(crop.height / 0.25, 0, 1), cmap="gray", vmin=0, vmax=1)
            top.axis("off")
            bottom.axis("off")
    fig.suptitle("64x64 crops from the head camera: colour (grey = masked out) and relief")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs"))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=150)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scene = Scene()
    segmenter = TabletopSegmenter(scene.camera)
    scene_figure(scene, segmenter, args.out / "world_scene.png")
    crops_figure(scene, segmenter, args.out / "world_crops.png")
    vision, motion = {}, {}
    env = None
    for seed in range(args.seeds):
        extractor = fit_default_extractor(scene, segmenter, random_state=seed)
        vision[seed] = vision_figures(extractor, scene, segmenter, 100 + seed)
        env = env or TabletopEnv(extractor=extractor)
        motion[seed] = motion_figures(env, 200 + seed, args.steps)
    scene.close()
    assert env is not None
    env.close()
    print(json.dumps({"vision": _summaries(vision), "motion": _summaries(motion)}, indent=1))


def _summaries(figures: dict[int, dict[str, float]]) -> dict[str, dict[str, object]]:
    """Per figure: the value of every seed, their mean, minimum and maximum."""
    out = {}
    for name in next(iter(figures.values())):
        v = {seed: round(f[name], 3) for seed, f in figures.items()}
        values = list(v.values())
        out[name] = {"per_seed": v, "mean": round(float(np.mean(values)), 3)}
        out[name] |= {"min": min(values), "max": max(values)}
    return out


if __name__ == "__main__":
    main()
