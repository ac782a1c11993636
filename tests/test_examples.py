"""The example of using the architecture on recorded data runs and understands a novel sentence."""

from __future__ import annotations

import runpy
from pathlib import Path

from cogarch.world.partner import parse

EXAMPLE = Path(__file__).parents[1] / "examples" / "recorded_data.py"


def test_recorded_data_example() -> None:
    main = runpy.run_path(str(EXAMPLE))["main"]
    out = main()  # the example's own configuration: it takes about two seconds
    # "shaking the ball is not good" never occurs in the records, but its words do
    assert (out["understood motion"], out["understood reward"]) == ("shake", "negative")
    said = parse(out["robot says"])  # the 6th record: shaking a maraca is good
    assert (said.object, said.motion) == ("maraca", "shake")
