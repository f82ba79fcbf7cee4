"""Fatigue panel: capacity and load over the schedule for the selected joint.

The Ma model and the three-compartment model are drawn side by side, endurance marked.
"""

from __future__ import annotations

import math

import numpy as np
import viser
import viser.uplot

from app.pipeline.results import JointFatigue

from ..formatting import fatigue_markdown

MOST_LOADED = "most loaded"


def _endurance_marker(t_s: np.ndarray, endurance_s: float) -> np.ndarray:
    """A step that jumps from 0 to 1 at the endurance: drawn as a vertical mark."""
    if math.isinf(endurance_s):
        return np.zeros_like(t_s)
    return (t_s >= endurance_s).astype(float) * 1.05


def _series() -> tuple[viser.uplot.Series, ...]:
    return (
        viser.uplot.Series(label="t (s)"),
        viser.uplot.Series(label="Ma", stroke="#1f77b4", width=2),
        viser.uplot.Series(label="3CC", stroke="#2ca02c", width=2),
        viser.uplot.Series(label="load", stroke="#d62728", width=2, dash=(6.0, 4.0)),
        viser.uplot.Series(label="Ma fails", stroke="#1f77b4", width=1, dash=(2.0, 2.0)),
        viser.uplot.Series(label="3CC fails", stroke="#2ca02c", width=1, dash=(2.0, 2.0)),
    )


class FatiguePanel:
    """One uPlot chart of the selected joint: both models' capacity, the load, the endurances.

    The Ma model and the three-compartment model are drawn side by side on the same axes;
    each endurance is marked by a step from 0 to the top of the chart.

    Args:
        gui: Where to put it.
        joints: Joint names for the selector.
        on_select: Called with a joint name, or None for the most loaded one.
    """

    def __init__(self, gui: viser.GuiApi, joints: list[str], on_select) -> None:  # noqa: ANN001
        self.joint = gui.add_dropdown("Joint", (MOST_LOADED, *joints), initial_value=MOST_LOADED)
        self.joint.on_update(
            lambda e: on_select(None if e.target.value == MOST_LOADED else e.target.value)
        )
        self.text = gui.add_markdown("")
        empty = (np.array([0.0, 1.0]), *(np.zeros(2) for _ in range(5)))
        self.chart = gui.add_uplot(
            empty,
            _series(),
            title="Capacity and load over the schedule",
            scales={
                "x": viser.uplot.Scale(time=False, auto=True),
                "y": viser.uplot.Scale(auto=False, range=(0.0, 1.1)),
            },
            axes=(
                viser.uplot.Axis(label="time (s)"),
                viser.uplot.Axis(label="capacity"),
            ),
            aspect=1.3,
        )

    def show(self, joint: JointFatigue) -> None:
        """Draw one joint's curves and endurances."""
        t = np.asarray(joint.t_s, dtype=float)
        self.text.content = fatigue_markdown(joint)
        self.chart.data = (
            t,
            np.asarray(joint.capacity, dtype=float),
            np.asarray(joint.capacity_3cc, dtype=float),
            np.asarray(joint.load, dtype=float),
            _endurance_marker(t, joint.ma.endurance_s),
            _endurance_marker(t, joint.three_compartment.endurance_s),
        )
