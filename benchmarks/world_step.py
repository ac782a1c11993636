"""Cost of one world step (docs/world.md): perception + partner, and the arm's motions.

``step_ms`` is what the robot pays per step besides moving, on a full desk (8 candidates, the
worst case) that did not change since its last look: the environment's look at the desk
(``TabletopEnv._observe``, what ``env.step`` does after every motion: in the release 94f26eb
a jittered render, segmentation and features; now the last render seen from a new jittered
view, its segmentation and features kept, that view's image made only when something asks for
``env.frame``, as the teaching page does) and the partner's reaction; ``seen_step_ms`` the same
with the image asked for. ``fresh_ms`` is the
look after the desk changed (render, segmentation, features), with its ``parts``.
``motion_ms`` is the mean cost of executing one motion (pick-up, grasp, shake, clean-up)
kinematically, and of sensing it: timing the commanded path with execution noise and its
joint histogram. ``env_step_ms`` is the median ``env.step`` of 16 pick-up -> grasp ->
clean-up cycles (data1, then data2), the motions and every look included. Medians over
``--repeats`` runs.

``--baseline REF`` also runs this script on the code of commit ``REF`` (a temporary
``git worktree`` with its own PYTHONPATH; the release before the cached camera is 94f26eb)
in the same invocation, and prints both and their ratio.

    python benchmarks/world_step.py [--repeats 30] [--json] [--baseline REF] [--spread DESKS]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

import numpy as np

from baseline import checkout, ratio, run_json

try:
    from cogarch.tabletop.names import MOTIONS
    from cogarch.tabletop.world import Partner, TabletopEnv, toy
    from cogarch.tabletop.world.arm import execute
except ModuleNotFoundError:  # a --baseline commit from before the task moved to cogarch.tabletop
    from cogarch.world import Partner, TabletopEnv, toy  # type: ignore[no-redef]
    from cogarch.world.arm import execute  # type: ignore[no-redef]

    from cogarch.names import MOTIONS  # type: ignore[no-redef]


def median_ms(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``fn()`` in milliseconds."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1000.0 * statistics.median(times)


def measure(repeats: int) -> dict[str, object]:
    """Every figure of the module docstring, in milliseconds, on this process's cogarch."""
    env = TabletopEnv(random_state=0)
    env.reset(seed=0)
    scene, segmenter, extractor = env.scene, env.segmenter, env.extractor
    partner = Partner(random_state=0)
    category = toy(scene.on_desk()[0]).category

    def look_and_react() -> None:
        env._observe()  # what env.step does to look at the desk, in either version
        partner.react(category, "grasp", True, ())

    jitter = np.random.default_rng(1)
    parts = {
        "render": median_ms(lambda: scene.render(rng=jitter), repeats),
        "segment": median_ms(lambda: segmenter.segment(scene.render(rng=jitter)), repeats),
    }
    parts["segment"] -= parts["render"]
    crops = [c.crop for c in segmenter.segment(scene.render(rng=jitter))]
    parts["features"] = median_ms(lambda: extractor.transform(crops), repeats)
    parts["partner"] = median_ms(lambda: partner.react(category, "grasp", True, ()), repeats)
    env._observe()
    step_ms = median_ms(look_and_react, repeats)
    # A release without env.frame made the image at every look (in _observe) already.
    image = (lambda: env.frame) if hasattr(type(env), "frame") else (lambda: None)
    seen_ms = median_ms(lambda: (look_and_react(), image()), repeats)

    motion_times: dict[str, list[float]] = {m: [] for m in MOTIONS}
    sensor = env.sensors["motion"]
    rng = np.random.default_rng(0)
    while len(motion_times["pick_up"]) < repeats:
        if not scene.on_desk():
            scene.lay_out("data1", rng)
        for motion in MOTIONS:
            start = time.perf_counter()
            with scene.arm.recording() as path:
                if motion == "pick_up":
                    scene.pick_up(scene.on_desk()[0])
                else:
                    getattr(scene, motion)()
            sensor.histogram(execute(path, env.execution, rng))
            motion_times[motion].append(1000.0 * (time.perf_counter() - start))
    per_motion = {m: statistics.median(t) for m, t in motion_times.items()}

    env.reset(seed=1)
    full = []
    cycle = [MOTIONS.index(m) for m in ("pick_up", "grasp", "clean_up")]
    for k in range(3 * 16):  # 16 pick-up -> grasp -> clean-up cycles: data1, then data2
        action = np.array([0, cycle[k % 3]])
        start = time.perf_counter()
        env.step(action)
        full.append(1000.0 * (time.perf_counter() - start))
    env.close()
    return {
        "step_ms": round(step_ms, 2),
        "seen_step_ms": round(seen_ms, 2),
        "fresh_ms": round(parts["render"] + parts["segment"] + parts["features"], 2),
        "motion_ms": round(statistics.mean(per_motion.values()), 2),
        "env_step_ms": round(statistics.median(full), 2),
        "parts": {k: round(v, 2) for k, v in parts.items()},
        "per_motion": {k: round(v, 2) for k, v in per_motion.items()},
    }


def spread(desks: int) -> dict[str, float]:
    """How much the features of one toy vary between the robot's choices on one desk: on
    ``desks`` data1 layouts, five pick-up -> grasp -> clean-up cycles each (the last candidate
    picked), the L1 distance between the row-normalised features of every toy still on the
    desk at two successive choices (mean and standard deviation over the pairs)."""
    env = TabletopEnv(random_state=0)
    pick, grasp, clean = (MOTIONS.index(m) for m in ("pick_up", "grasp", "clean_up"))
    distances: list[float] = []
    for seed in range(desks):
        obs, info = env.reset(seed=seed)
        before: dict[str, np.ndarray] = {}
        for _ in range(5):
            rows = obs["candidates"][: len(info["candidate_ids"])]
            now = dict(
                zip(info["candidate_ids"], rows / rows.sum(axis=1, keepdims=True), strict=True)
            )
            distances += [float(np.abs(now[i] - before[i]).sum()) for i in now if i in before]
            before = now
            env.step(np.array([len(now) - 1, pick]))
            env.step(np.array([0, grasp]))
            obs, _, _, _, info = env.step(np.array([0, clean]))
    env.close()
    return {
        "pairs": len(distances),
        "mean_l1": float(np.mean(distances)),
        "sd_l1": float(np.std(distances)),
    }


def baseline(ref: str, repeats: int, extra: tuple[str, ...] = ()) -> dict[str, object]:
    """:func:`measure` on the code of commit ``ref``: this script, run in a temporary
    ``git worktree`` of ``ref`` with that worktree's ``src`` on PYTHONPATH (``baseline.py``)."""
    with checkout(ref) as tree:
        return run_json(tree, [__file__, "--json", "--repeats", str(repeats), *extra])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    parser.add_argument("--baseline", metavar="REF", help="also measure commit REF, and ratios")
    parser.add_argument(
        "--spread", type=int, metavar="DESKS", help="only the features' spread (spread())"
    )
    args = parser.parse_args()

    if args.spread:
        extra = ("--spread", str(args.spread))
        before_spread = baseline(args.baseline, args.repeats, extra) if args.baseline else None
        print(json.dumps({"now": spread(args.spread), "baseline": before_spread}))
        return

    before = baseline(args.baseline, args.repeats) if args.baseline else None
    now = measure(args.repeats)
    keys = ("step_ms", "fresh_ms", "motion_ms", "env_step_ms")
    if before is not None:  # a release without the lazy image made it at every look
        before.setdefault("seen_step_ms", before["step_ms"])
        keys = ("step_ms", "seen_step_ms", "fresh_ms", "motion_ms", "env_step_ms")
    if args.json:
        result = {**now}
        if before is not None:
            result["baseline"] = {"ref": args.baseline, **before}
            result["ratio"] = {k: ratio(now[k], before[k]) for k in keys}  # type: ignore[arg-type]
        print(json.dumps(result))
        return
    if before is not None:
        print(f"{'figure':<12} {args.baseline:>10} {'now':>10} {'ratio':>7}")
        for k in keys:
            b, n = float(before[k]), float(now[k])  # type: ignore[arg-type]
            print(f"{k:<12} {b:>8.1f} ms {n:>7.1f} ms {n / b:>7.3f}")
        return
    print(f"world step without motion (full desk, unchanged): {now['step_ms']:.1f} ms")
    print(f"same, its image made (env.frame): {now['seen_step_ms']:.1f} ms")
    print(f"look after the desk changed: {now['fresh_ms']:.1f} ms")
    print("  " + ", ".join(f"{k} {v:.1f} ms" for k, v in now["parts"].items()))  # type: ignore[union-attr]
    print(f"motion execution and sensing: {now['motion_ms']:.1f} ms mean")
    print("  " + ", ".join(f"{k} {v:.1f} ms" for k, v in now["per_motion"].items()))  # type: ignore[union-attr]
    print(f"env.step with motion, median over 48 steps: {now['env_step_ms']:.1f} ms")


if __name__ == "__main__":
    main()
