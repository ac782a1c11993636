"""Speed of ``cogarch import-bag`` against the recording's real time (target: >= 10x).

Imports each example bag of examples/bags (the simulated robot's, ROS 1 and ROS 2) with its
mapping, in process, ``--repeats`` times, and reports the recording's duration (its first to
last message), the median import time (reading, joint histograms, segmentation, the codebook
learnt on the bag's images, the visual features, the dataset written), wall-clock and CPU
(the process's, all threads: what the import costs on a machine other jobs also load), and the
recording's duration over each.

    python benchmarks/import_bag.py [--repeats 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from rosbags.highlevel import AnyReader

from cogarch.tabletop.bags.importer import import_bags

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "bags"
BAGS = ("sim.bag", "sim_ros2")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    args = parser.parse_args()
    figures = {}
    for name in BAGS:
        bag = EXAMPLES / name
        with AnyReader([bag]) as reader:
            real_s = reader.duration / 1e9
        wall, cpu = [], []
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(args.repeats):
                start, start_cpu = time.perf_counter(), time.process_time()
                imported = import_bags([bag], EXAMPLES / "sim.toml", Path(tmp) / f"data{i}")
                wall.append(time.perf_counter() - start)
                cpu.append(time.process_time() - start_cpu)
        import_s, cpu_s = statistics.median(wall), statistics.median(cpu)
        figures[name] = {
            "rows": imported.dataset.n_rows,
            "real_time_s": round(real_s, 3),
            "import_s": round(import_s, 3),
            "import_cpu_s": round(cpu_s, 3),
            "times_real_time": round(real_s / import_s, 1),
            "times_real_time_cpu": round(real_s / cpu_s, 1),
        }
    if args.json:
        print(json.dumps({"bags": figures}))
        return
    for name, f in figures.items():
        print(
            f"{name}: {f['rows']} rows, recording {f['real_time_s']:.1f} s, import "
            f"{f['import_s']:.2f} s ({f['import_cpu_s']:.2f} s CPU): {f['times_real_time']:.1f}x "
            f"real time ({f['times_real_time_cpu']:.1f}x by CPU)"
        )


if __name__ == "__main__":
    main()
