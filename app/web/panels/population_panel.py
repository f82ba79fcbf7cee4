"""Population panel: share who complete the task, endurance distribution, 81 subgroups."""

from __future__ import annotations

import numpy as np
import viser
import viser.uplot

from app.pipeline.results import PopulationResult

from ..formatting import population_markdown, subgroups_markdown


class PopulationPanel:
    """Updated when a full (population) result arrives."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.text = gui.add_markdown("Population: computing…")
        self.histogram = gui.add_uplot(
            (np.array([0.0, 1.0]), np.zeros(2)),
            (
                viser.uplot.Series(label="endurance (s)"),
                viser.uplot.Series(
                    label="workers failing",
                    stroke="#9467bd",
                    width=2,
                    fill="rgba(148,103,189,0.25)",
                ),
            ),
            title="Endurance of the workers who fail",
            scales={"x": viser.uplot.Scale(time=False, auto=True)},
            axes=(viser.uplot.Axis(label="endurance (s)"), viser.uplot.Axis(label="workers")),
            aspect=1.6,
        )
        with gui.add_folder("Worker selection (81 subgroups)", expand_by_default=False):
            self.subgroups = gui.add_markdown("")

    def pending(self) -> None:
        """Mark the numbers as out of date while a new population runs."""
        if not self.text.content.endswith("(updating…)"):
            self.text.content = self.text.content + " (updating…)"

    def show(self, population: PopulationResult | None) -> None:
        """Draw a population result (or say there is none)."""
        if population is None:
            self.text.content = "Population: no loaded joint."
            return
        self.text.content = population_markdown(population)
        counts, edges = population.endurance_histogram(bins=24)
        # a step outline: each bin drawn flat from its left to its right edge
        x = np.repeat(edges, 2)[1:-1].astype(float)
        y = np.repeat(counts, 2).astype(float)
        self.histogram.data = (x, y)
        self.subgroups.content = subgroups_markdown(population)
