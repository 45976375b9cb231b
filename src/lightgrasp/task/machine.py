"""The pick-and-place state table: state -> (method, next states, outcomes it ends in).

:class:`~lightgrasp.task.pick.PickAndPlace` runs it: each state's method returns the next
state (one of ``next``) or an :class:`~lightgrasp.task.outcomes.Ended` (one of
``ends``); the loop refuses anything else. Faults raised by the helpers a state calls
(``TaskFault``, gate refusals, device errors) end the attempt from any state; a sensor
value out of range in a state with ``value_retry`` goes back to ``retry_to``
(fallback 4). After the attempt a halting outcome enters ``fault``, any other failure
``recover``.

:func:`mermaid` draws the diagram from this table (docs/DESIGN.md holds its output, a
test keeps the two equal); :func:`render_png` draws the same picture with matplotlib.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from lightgrasp.task.outcomes import Outcome, State


@dataclass(frozen=True)
class StateSpec:
    """One row of the table."""

    method: str  # the PickAndPlace method that runs the state
    next: tuple[State, ...]  # the states it may return
    ends: tuple[Outcome, ...] = ()  # the outcomes it may return itself
    value_retry: str = ""  # fallback 4 group: a value fault retries from retry_to
    retry_to: State | None = None


S, Out = State, Outcome
TABLE: dict[State, StateSpec] = {
    S.DETECT_FAR: StateSpec(
        "_detect_far", (S.ALIGN_BASE,), (Out.ITEM_ABSENT,), "far detection", S.DETECT_FAR
    ),
    S.ALIGN_BASE: StateSpec("_align_base", (S.DETECT_NEAR,)),
    S.DETECT_NEAR: StateSpec(
        "_detect_near",
        (S.PLAN_GRASP,),
        (Out.ITEM_ABSENT,),
        "near detection and grasp planning",
        S.DETECT_NEAR,
    ),
    S.PLAN_GRASP: StateSpec(
        "_plan_grasp", (S.APPROACH,), (), "near detection and grasp planning", S.DETECT_NEAR
    ),
    S.APPROACH: StateSpec("_approach", (S.GRASP,)),
    S.GRASP: StateSpec("_grasp", (S.LIFT,), (Out.GRASP_FAILED,)),
    S.LIFT: StateSpec("_lift", (S.CARRY,), (Out.GRASP_FAILED,)),
    S.CARRY: StateSpec("_carry", (S.PLACE,), (Out.GRASP_FAILED,)),
    S.PLACE: StateSpec("_place", (S.RETURN,)),
    S.RETURN: StateSpec("_return", (S.DONE,)),
    S.DONE: StateSpec("_done", (), (Out.DELIVERED,)),
}
FIRST = S.DETECT_FAR
HALTING = tuple(o for o in Outcome if o.halts)
NON_HALTING = tuple(o for o in Outcome if not o.halts and o is not Outcome.DELIVERED)


def mermaid() -> str:
    """The state diagram as Mermaid text, drawn from :data:`TABLE`."""
    lines = ["stateDiagram-v2", f"    [*] --> {FIRST.value}"]
    for state, spec in TABLE.items():
        for nxt in spec.next:
            lines.append(f"    {state.value} --> {nxt.value}")
        if spec.retry_to is not None:
            lines.append(f"    {state.value} --> {spec.retry_to.value}: value fault, retry")
        for out in spec.ends:
            target = "[*]" if out is Outcome.DELIVERED else out.value
            lines.append(f"    {state.value} --> {target}: {out.value}")
    for out in sorted({o for spec in TABLE.values() for o in spec.ends} - {Outcome.DELIVERED}):
        lines.append(f"    {out.value} --> {S.RECOVER.value}")
    lines.append(f"    any_state --> {S.FAULT.value}: {' / '.join(o.value for o in HALTING)}")
    lines.append(f"    any_state --> {S.RECOVER.value}: {' / '.join(o.value for o in NON_HALTING)}")
    lines += [f"    {S.RECOVER.value} --> [*]", f"    {S.FAULT.value} --> [*]"]
    return "\n".join(lines) + "\n"


def render_png(path: str | Path) -> Path:
    """The table as a picture: the states top to bottom, the transitions as arrows, the
    outcomes a state returns on the right (needs matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    states = list(TABLE)
    y = {s: -k for k, s in enumerate(states)}
    fig, ax = plt.subplots(figsize=(7.5, 9.0))
    box = {"boxstyle": "round,pad=0.3", "fc": "#e3f2fd", "ec": "#1565c0"}
    for s in states:
        ax.text(0.0, y[s], s.value, ha="center", va="center", bbox=box, fontsize=10)
    arrow = {"arrowstyle": "->", "color": "#1565c0"}
    for s, spec in TABLE.items():
        for nxt in spec.next:
            ax.annotate("", (0.0, y[nxt] + 0.25), (0.0, y[s] - 0.25), arrowprops=arrow)
        if spec.retry_to is not None and spec.retry_to is not s:
            loop = dict(arrow, connectionstyle="arc3,rad=-0.6", color="#6a1b9a")
            ax.annotate("", (-0.5, y[spec.retry_to]), (-0.5, y[s]), arrowprops=loop)
        elif spec.retry_to is s:
            ax.text(-0.6, y[s], "value fault: retry", ha="right", va="center", fontsize=8,
                    color="#6a1b9a")  # fmt: skip
        for k, out in enumerate(o for o in spec.ends if o is not Outcome.DELIVERED):
            yk = y[s] - 0.3 * k
            red = {"arrowstyle": "->", "color": "#b71c1c"}
            ax.annotate("", (1.2, yk), (0.6, yk), arrowprops=red)
            ax.text(1.25, yk, out.value, va="center", fontsize=8, color="#b71c1c")
    ax.text(0.0, y[S.DONE] - 1.0, "delivered", ha="center", va="center", fontsize=10,
            bbox={"boxstyle": "round", "fc": "#c8e6c9", "ec": "#2e7d32"})  # fmt: skip
    ax.annotate("", (0.0, y[S.DONE] - 0.8), (0.0, y[S.DONE] - 0.25), arrowprops=arrow)
    note = (
        f"any state -> fault: {', '.join(o.value for o in HALTING)} (halt)\n"
        f"any state -> recover: {', '.join(o.value for o in NON_HALTING)}\n"
        "purple: a value out of range retries (fallback 4)"
    )
    ax.text(-1.9, y[S.DONE] - 1.9, note, fontsize=8, va="top")
    ax.set_xlim(-2.0, 2.2)
    ax.set_ylim(y[S.DONE] - 2.6, 0.7)
    ax.axis("off")
    png = Path(path)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return png
