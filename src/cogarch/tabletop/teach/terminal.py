"""The teaching loop in a terminal (``cogarch teach --terminal``): rich prompts, one key a reward.

Each step shows what the robot did and says (the toy by its name, since a terminal shows no
camera image), asks for utterances, one per line (an empty line ends them; each is checked at
once and its unknown words named), then for the reward by a single key: ``+`` good, ``0``
nothing, ``-`` bad, ``q`` to stop (every answered step is already saved; ``--resume``
continues). After each episode it prints what the robot says it knows.
"""

from __future__ import annotations

from collections.abc import Callable

import click
from rich.console import Console
from rich.panel import Panel
from rich.table import Table

from cogarch.tabletop.teach.feedback import FeedbackError, parse_feedback
from cogarch.tabletop.teach.session import EpisodeReport, Pending, Session

__all__ = ["KEYS", "run_terminal"]

#: Reward keys (``q`` stops).
KEYS = {"+": 1, "=": 1, "0": 0, "-": -1}
_DID = {"pick_up": "picked up", "grasp": "grasped", "shake": "shook", "clean_up": "cleaned up"}


def _step_panel(session: Session, p: Pending) -> Panel:
    verb = _DID.get(p.motion, p.motion)
    did = (
        f"It {verb} the toy it holds ({p.object_id})."
        if p.was_holding
        else f"It {verb} {p.object_id} from the desk."
    )
    lines = [did]
    if p.reading.sentence is not None:
        confidence = f"  (confidence {p.reading.confidence:.2f})" if p.reading.confidence else ""
        lines.append(f"It says: [bold]{p.reading.sentence}[/bold]{confidence}")
    else:
        lines.append("It knows no words yet.")
    if p.asked:
        lines.append(f"[bold yellow]The robot asks: {session.question}[/bold yellow]")
    n = session.config.steps_per_episode
    title = f"episode {p.episode + 1} · step {p.step + 1}/{n} · reward so far "
    return Panel("\n".join(lines), title=title + f"{session.episode_reward:g}", expand=False)


def _report_table(report: EpisodeReport) -> Table:
    table = Table(title=f"after episode {report.episode}: what the robot knows")
    for column in ("toy (from the left)", "category", "probability", "its word"):
        table.add_column(column)
    for toy in report.desk:
        table.add_row(
            str(toy.position), str(toy.category), f"{toy.probability:.2f}", toy.word or ""
        )
    return table


def _utterances(session: Session, console: Console) -> list[str]:
    said: list[str] = []
    while True:
        line = console.input("say ([dim]Enter alone: done[/dim]) > ")
        if not line.strip():
            return said
        try:
            (checked,) = parse_feedback(0, [line], session.model.vocabulary).utterances
        except FeedbackError as exc:
            console.print(f"[red]{exc}[/red]")
            continue
        if checked.unknown:
            console.print(f"words it does not know (left out): {', '.join(checked.unknown)}")
        said.append(checked.text)


def _reward(console: Console, read_key: Callable[[], str]) -> int | None:
    """The reward key pressed, or None for ``q`` (stop)."""
    console.print("reward: [green]+[/green] good  [bold]0[/bold] nothing  [red]-[/red] bad  q stop")
    while True:
        key = read_key()
        if key in ("q", "Q", "\x03", "\x04"):
            return None
        if key in KEYS:
            console.print(f"reward {KEYS[key]:+d}")
            return KEYS[key]


def run_terminal(
    session: Session,
    console: Console | None = None,
    read_key: Callable[[], str] = click.getchar,
) -> int:
    """Teach until the person stops; returns the number of steps answered in this run."""
    console = Console() if console is None else console
    answered = 0
    while True:
        console.print(_step_panel(session, session.pending))
        try:
            said = _utterances(session, console)
            reward = _reward(console, read_key)
        except (EOFError, KeyboardInterrupt):
            reward = None
        if reward is None:
            console.print(f"stopped; {answered} steps answered now, all saved in {session.out}")
            return answered
        if session.pending.step + 1 == session.config.steps_per_episode:
            console.print("the robot is learning…")
        outcome = session.answer(reward, said)
        answered += 1
        if outcome.report is not None:
            report = outcome.report
            console.print(
                f"It says: [bold]{report.sentence or '(no sentence yet)'}[/bold]; "
                f"reward {report.reward:g}, {report.questions} questions, "
                f"learnt in {report.learn_s:.2f} s"
            )
            console.print(_report_table(report))
