"""Cost of teaching over HTTP (``cogarch teach``): a click to the next step, and learning.

A ``cogarch teach`` server (episodes of ``--steps`` steps) is driven over HTTP as the page
drives it, by a scripted person who names the toy and says what the robot did. ``click_ms`` is
the time from sending an answer to having the next step's JSON (the answer recorded in SQLite,
nothing learnt, the robot's decision and motion, the render, its sentence, the image encoded and
sent): median and 90th percentile over every step but the episodes' last. ``learn_s`` is the
server's own time for learning each episode online (Algorithm 1, in the results), and
``episode_end_ms`` the whole answer that ends an episode (learning, what the robot knows, saving
the model, the next step). Targets: click median <= 200 ms, learning <= 2 s.

    python benchmarks/teach.py [--episodes 3] [--steps 10] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from cogarch.tabletop.teach.client import TeachServer
from cogarch.tabletop.world.lexicon import LEXICON
from cogarch.tabletop.world.objects import toy


def says(state: dict) -> tuple[int, list[str]]:
    """The scripted person's reward and utterances for a step."""
    noun = LEXICON.objects[toy(state["object_id"]).category][0]
    forms = LEXICON.verbs[state["motion"]][0]
    said = [f"{noun} da yo"] if state["question"] else []
    reward = 1 if state["motion"] in ("grasp", "shake") else 0
    return reward, [*said, f"{noun} wo {forms.get('past', forms.get('dictionary'))} ne"]


def cpu_ms(pid: int) -> float | None:
    """User + system CPU time of process ``pid`` so far (Linux /proc), or None elsewhere."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return 1000.0 * (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        server = TeachServer.start(Path(tmp) / "run", "--steps-per-episode", str(args.steps))
        try:
            client = server.client()
            state = client.state()
            click_ms, end_ms, learn_s, click_cpu = [], [], [], []
            pid = server.process.pid
            for _ in range(args.episodes * args.steps):
                reward, utterances = says(state)
                last = state["step"] == state["steps_per_episode"]
                cpu, start = cpu_ms(pid), time.perf_counter()
                reply = client.answer(reward, utterances)
                elapsed = 1000.0 * (time.perf_counter() - start)
                if cpu is not None and not last:
                    click_cpu.append(cpu_ms(pid) - cpu)
                if reply.status != 200:
                    raise RuntimeError(f"the server refused an answer: {reply.body}")
                (end_ms if last else click_ms).append(elapsed)
                if last:
                    learn_s.append(reply.body["report"]["learn_s"])
                state = reply.body["state"]
        finally:
            server.stop()

    deciles = statistics.quantiles(click_ms, n=10)
    figures = {
        "steps_per_episode": args.steps,
        "click_ms": {
            "median": round(statistics.median(click_ms), 1),
            "p90": round(deciles[-1], 1),
            "n": len(click_ms),
        },
        "click_cpu_ms": round(statistics.median(click_cpu), 1) if click_cpu else None,
        "learn_s": [round(s, 3) for s in learn_s],
        "episode_end_ms": [round(ms, 1) for ms in end_ms],
    }
    if args.json:
        print(json.dumps(figures))
        return
    click = figures["click_ms"]
    print(
        f"click to next step: median {click['median']} ms, p90 {click['p90']} ms over "
        f"{click['n']} steps (target <= 200 ms median)"
    )
    print(f"server CPU per click: median {figures['click_cpu_ms']} ms")
    print(f"learning after each {args.steps}-step episode: {figures['learn_s']} s (target <= 2 s)")
    print(f"the whole answer that ends an episode: {figures['episode_end_ms']} ms")


if __name__ == "__main__":
    main()
