"""Cost of one world step (docs/world.md): perception + partner, and the arm's motions.

``step_ms`` is what the robot pays per step besides moving: render the head camera (jittered),
segment the desk from depth, compute the features of every candidate and let the partner react,
measured on a full desk (8 candidates, the worst case). ``motion_ms`` is the mean cost of
executing one motion (pick-up, grasp, shake, clean-up) kinematically, and of sensing it: timing
the commanded path with execution noise and its joint histogram. Medians over ``--repeats``
runs.

    python benchmarks/world_step.py [--repeats 30] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

import numpy as np

from cogarch.tabletop.names import MOTIONS
from cogarch.tabletop.world import Partner, TabletopEnv, toy
from cogarch.tabletop.world.arm import execute


def median_ms(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``fn()`` in milliseconds."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1000.0 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--json", action="store_true", help="print {step_ms, motion_ms} only")
    args = parser.parse_args()

    env = TabletopEnv(random_state=0)
    env.reset(seed=0)
    scene, segmenter, extractor = env.scene, env.segmenter, env.extractor
    partner = Partner(random_state=0)
    category = toy(scene.on_desk()[0]).category

    jitter = np.random.default_rng(1)

    def perceive_and_react() -> None:
        found = segmenter.segment(scene.render(rng=jitter))
        extractor.transform([c.crop for c in found])
        partner.react(category, "grasp", True, ())

    parts = {
        "render": median_ms(lambda: scene.render(rng=jitter), args.repeats),
        "segment": median_ms(lambda: segmenter.segment(scene.render(rng=jitter)), args.repeats),
    }
    parts["segment"] -= parts["render"]
    crops = [c.crop for c in segmenter.segment(scene.render(rng=jitter))]
    parts["features"] = median_ms(lambda: extractor.transform(crops), args.repeats)
    parts["partner"] = median_ms(lambda: partner.react(category, "grasp", True, ()), args.repeats)
    step_ms = median_ms(perceive_and_react, args.repeats)

    motion_times: dict[str, list[float]] = {m: [] for m in MOTIONS}
    sensor = env.sensors["motion"]
    rng = np.random.default_rng(0)
    while len(motion_times["pick_up"]) < args.repeats:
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
    motion_ms = statistics.mean(per_motion.values())

    env.reset(seed=1)
    full = []
    cycle = [MOTIONS.index(m) for m in ("pick_up", "grasp", "clean_up")]
    for k in range(3 * 16):  # 16 pick-up -> grasp -> clean-up cycles: data1, then data2
        action = np.array([0, cycle[k % 3]])
        start = time.perf_counter()
        env.step(action)
        full.append(1000.0 * (time.perf_counter() - start))
    env.close()

    if args.json:
        print(json.dumps({"step_ms": round(step_ms, 2), "motion_ms": round(motion_ms, 2)}))
        return
    print(f"world step without motion (full desk, 8 candidates): {step_ms:.1f} ms (target <= 50)")
    print("  " + ", ".join(f"{k} {v:.1f} ms" for k, v in parts.items()))
    print(f"motion execution and sensing: {motion_ms:.1f} ms mean")
    print("  " + ", ".join(f"{k} {v:.1f} ms" for k, v in per_motion.items()))
    print(f"env.step with motion, median over {len(full)} steps: {statistics.median(full):.1f} ms")


if __name__ == "__main__":
    main()
