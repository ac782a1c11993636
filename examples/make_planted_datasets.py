"""Make examples/sensors_dataset/ and examples/english_dataset/: planted datasets of another robot.

Both are planted datasets (:mod:`cogarch.data.planted`) of the shapes of tests/dataset_shapes.py,
drawn with seed 0: ``sensors_dataset`` is ``no_language`` (three concepts read from four sensors,
no utterances, no language module), ``english_dataset`` is ``english`` (an action, a thing and a
verdict, each from its sensor and from English words). Each directory gets its ``agent.toml``
and, in ``new_rows/``, six new rows from the same planted categories (seed 1) for ``cogarch
predict``; the English new rows have no utterances, so the robot describes what it senses. The
data files are replaced; each directory's README.md is kept.

    python examples/make_planted_datasets.py [--out examples]
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
from cogarch.data.planted import plant  # noqa: E402
from dataset_shapes import SHAPES  # noqa: E402

#: Example directory: (shape, rows).
EXAMPLES = {"sensors_dataset": ("no_language", 90), "english_dataset": ("english", 120)}
NEW_ROWS = 6


def make(name: str, out: Path) -> Path:
    """Write the example ``name`` as ``out/name``, keeping its README.md."""
    shape, n_rows = EXAMPLES[name]
    planted = plant(SHAPES[shape].spec(n_rows), 0)
    new = planted.more(NEW_ROWS, 1)
    new.dataset = dataclasses.replace(new.dataset, utterances=None)
    target = out / name
    with tempfile.TemporaryDirectory(dir=out) as tmp:
        built = planted.write(Path(tmp) / name)
        new.write(built / "new_rows", agent=False)
        if (target / "README.md").is_file():
            shutil.copy2(target / "README.md", built / "README.md")
        if target.exists():
            shutil.rmtree(target)
        built.rename(target)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args()
    for name in EXAMPLES:
        print(make(name, args.out))


if __name__ == "__main__":
    main()
