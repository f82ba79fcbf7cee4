"""Results panel: the DOF table (rows over thresholds highlighted), balance, low back."""

from __future__ import annotations

import viser

from app.pipeline import Assessment

from ..formatting import (
    HIGHLIGHT_PERCENT_CAPABLE,
    HIGHLIGHT_RELATIVE_LOAD,
    balance_markdown,
    dof_table_markdown,
    legend_markdown,
    low_back_markdown,
    warnings_markdown,
)


class ResultsPanel:
    """Markdown tables, rewritten on every result."""

    def __init__(self, gui: viser.GuiApi) -> None:
        gui.add_markdown(legend_markdown())
        self.balance = gui.add_markdown("")
        self.low_back = gui.add_markdown("")
        gui.add_markdown(
            f"⚠ rows: at least {HIGHLIGHT_RELATIVE_LOAD * 100:.0f} % of strength or under "
            f"{HIGHLIGHT_PERCENT_CAPABLE:.0f} % capable."
        )
        self.table = gui.add_markdown("")
        with gui.add_folder("Warnings", expand_by_default=False):
            self.warnings = gui.add_markdown("")

    def show(self, assessment: Assessment) -> None:
        """Rewrite the tables."""
        self.table.content = dof_table_markdown(assessment.dofs)
        self.balance.content = balance_markdown(assessment.balance)
        self.low_back.content = low_back_markdown(assessment.low_back)
        self.warnings.content = warnings_markdown(assessment) or "None."
