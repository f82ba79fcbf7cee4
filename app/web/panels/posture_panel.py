"""Posture panel: a slider per DOF (degrees, within its limits), locks, resets, hand orientation.

Grouped by body part; the joint selected (from the dropdown or by clicking a segment in the
3D view) has its sliders, lock and reset at the top. A slider sets its DOF and holds it there
(its lock ticks); the IK then meets the targets with the other joints. The edits are
:mod:`app.web.edits.posture`; what is set is saved, assessed and reported with the study.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from functools import partial

import viser

from app.pipeline import Assessment
from app.scenario import Scenario
from human_model.skeleton import dof_specs
from human_model.transforms import rotation_to_wxyz

from ..edits import (
    BODY_PARTS,
    HANDS,
    joint_dofs,
    limits_deg,
    locked_dofs,
    part_dofs,
    with_dof_angle,
    with_hand_orientation,
    with_joint_reset,
    with_locks,
    with_posture_reset,
)
from .common import EditContext, Field

SLIDER_STEP_DEG = 0.5
MAX_JOINT_DOFS = 3
"""Most DOF of one joint (the shoulder and hip have three)."""
SHOWN_DECIMALS = 1
"""Slider values are shown rounded to this many decimals of a degree."""


class PosturePanel:
    """The posture's controls.

    Args:
        gui: Where the controls go (the Posture tab).
        ctx: The edit context.
        latest: The newest assessment shown (None before the first).
    """

    def __init__(
        self, gui: viser.GuiApi, ctx: EditContext, latest: Callable[[], Assessment | None]
    ) -> None:
        self.ctx = ctx
        self._latest = latest
        self._limits = limits_deg()
        self._joints = joint_dofs()
        self._hints = {s.name: f"+ = {s.positive_direction}" for s in dof_specs()}
        self.status = gui.add_markdown("Posture: solving…")
        gui.add_markdown(
            "A slider sets its joint and **holds** it there (its lock ticks); the hands keep "
            "their targets with the other joints. Untick a lock, or reset, to let the IK move "
            "it again. Click a body segment to pick its joint."
        )
        self.joint = gui.add_dropdown("Joint", tuple(self._joints), initial_value="r_elbow")
        self.slots = [
            gui.add_slider(
                f"DOF {k + 1}", min=-180.0, max=180.0, step=SLIDER_STEP_DEG, initial_value=0.0
            )
            for k in range(MAX_JOINT_DOFS)
        ]
        self.joint_lock = gui.add_checkbox("Lock this joint", initial_value=False)
        self.joint_reset = gui.add_button("Reset joint to solved")
        self.reset_all = gui.add_button("Reset all joints to solved")
        self.oriented = {
            hand: gui.add_checkbox(
                f"Orient the {hand.replace('_', ' ')} (rotate gizmo)",
                initial_value=False,
                hint="Solve the hand's orientation too (e.g. the drill's axis into the hole); "
                "off: position only.",
            )
            for hand in HANDS
        }
        self.sliders: dict[str, viser.GuiSliderHandle[float]] = {}
        self.joint_locks: dict[str, viser.GuiCheckboxHandle] = {}
        self.part_locks: dict[str, viser.GuiCheckboxHandle] = {}
        for part, joints in BODY_PARTS.items():
            with gui.add_folder(part.capitalize(), expand_by_default=False):
                self.part_locks[part] = gui.add_checkbox(f"Lock the {part}", initial_value=False)
                for joint in joints:
                    self.joint_locks[joint] = gui.add_checkbox(f"Lock {joint}", initial_value=False)
                    for dof in self._joints[joint]:
                        lo, hi = self._limits[dof]
                        self.sliders[dof] = gui.add_slider(
                            dof,
                            min=round(lo, 3),
                            max=round(hi, 3),
                            step=SLIDER_STEP_DEG,
                            initial_value=min(max(0.0, lo), hi),
                            hint=self._hints[dof],
                        )
        self._joint_shown = "r_elbow"
        """The joint whose sliders are at the top."""
        self._angles_deg: dict[str, float] = {}
        """The angles shown (the newest non-live assessment's), degrees."""
        self._bind_all()
        self._show_joint(self.joint.value)

    # ----------------------------------------------------------------- wiring
    def _bind_all(self) -> None:
        # every study input goes through ctx.watch: a value put back after a refusal can then
        # never be read by the next queued callback as the browser's (app.web.pending)
        for dof, slider in self.sliders.items():
            self._watch_slider(slider, partial(_same, dof))
        for k, slot in enumerate(self.slots):
            self._watch_slider(slot, partial(self._slot_dof, k))
        for joint, box in self.joint_locks.items():
            self._watch_lock(box, partial(self._joints.__getitem__, joint))
        for part, box in self.part_locks.items():
            self._watch_lock(box, partial(part_dofs, part))
        self._watch_lock(self.joint_lock, lambda: self._joints.get(self._joint_shown, ()))
        self.joint.on_update(self._joint_chosen)
        self.joint_reset.on_click(self._reset_joint)
        self.reset_all.on_click(self._reset_all)
        for hand, box in self.oriented.items():
            field = Field(box, partial(_oriented, hand=hand))
            self.ctx.watch(field, self._orientation_callback(hand, field))

    def _slot_dof(self, k: int) -> str | None:
        dofs = self._joints.get(self.joint.value, ())
        return dofs[k] if k < len(dofs) else None

    def _watch_slider(
        self, handle: viser.GuiSliderHandle[float], dof_of: Callable[[], str | None]
    ) -> None:
        field = Field(handle, lambda _s: self._shown_angle(dof_of()))

        def callback(event: viser.GuiEvent) -> None:
            dof = dof_of()
            if dof is None:
                return
            value = event.target.value
            self.ctx.apply(
                event, lambda s: with_dof_angle(s, dof, value), f"gui:posture.{dof}", field
            )

        self.ctx.watch(field, callback)

    def _shown_angle(self, dof: str | None) -> float | None:
        return None if dof is None else self._angles_deg.get(dof)

    def _watch_lock(
        self, box: viser.GuiCheckboxHandle, dofs_of: Callable[[], tuple[str, ...]]
    ) -> None:
        field = Field(box, lambda s: _all_locked(s, dofs_of()))

        def callback(event: viser.GuiEvent) -> None:
            dofs, lock = dofs_of(), event.target.value
            self.ctx.apply(
                event,
                lambda s: with_locks(s, dofs, lock, self._angles_deg),
                "gui:posture.lock",
                field,
            )

        self.ctx.watch(field, callback)

    def _orientation_callback(self, hand: str, field: Field):  # noqa: ANN202
        def callback(event: viser.GuiEvent) -> None:
            assessment = self._latest()
            if assessment is None or assessment.kinematics is None:
                self.ctx.restore(field)
                return
            placement = assessment.kinematics.frame(hand)
            position = tuple(float(c) for c in placement.translation)
            wxyz = tuple(float(c) for c in rotation_to_wxyz(placement.rotation))
            on = event.target.value
            self.ctx.apply(
                event,
                lambda s: with_hand_orientation(s, hand, on, position, wxyz),
                f"gui:posture.{hand}_orientation",
                field,
            )

        return callback

    def _joint_chosen(self, _event: viser.GuiEvent) -> None:
        if self.ctx.is_syncing():
            return
        joint = self.joint.value
        if joint not in self._joints:  # a value no browser GUI can send: put the shown one back
            with self.ctx.syncing():
                self.joint.value = self._joint_shown  # type: ignore[misc]
            return
        self._show_joint(joint)

    def _reset_joint(self, event: viser.GuiEvent) -> None:
        joint = self._joint_shown
        self.ctx.apply(event, lambda s: with_joint_reset(s, joint), "gui:posture.reset_joint")

    def _reset_all(self, event: viser.GuiEvent) -> None:
        self.ctx.apply(event, with_posture_reset, "gui:posture.reset_all")

    # ------------------------------------------------------------------- view
    def select(self, joint: str | None) -> None:
        """Show ``joint``'s sliders at the top (a segment was clicked); None: no change."""
        if joint is None or joint not in self._joints:
            return
        with self.ctx.syncing():
            if self.joint.value != joint:
                self.joint.value = joint  # type: ignore[misc]
        self._show_joint(joint)

    def _show_joint(self, joint: str) -> None:
        """The joint's DOF in the top sliders (labels, limits, angles) and its lock."""
        self._joint_shown = joint
        dofs = self._joints.get(joint, ())
        with self.ctx.syncing():
            for k, slot in enumerate(self.slots):
                if k >= len(dofs):
                    slot.visible = False
                    continue
                lo, hi = self._limits[dofs[k]]
                slot.label = dofs[k]
                slot.min, slot.max = round(lo, 3), round(hi, 3)
                slot.hint = self._hints[dofs[k]]
                self._write(slot, self._angles_deg.get(dofs[k]))
                slot.visible = True
            self.ctx.write(self.joint_lock, _all_locked(self.ctx.state.scenario, dofs))

    def _write(self, slider: viser.GuiSliderHandle[float], angle_deg: float | None) -> None:
        """Show an angle (rounded), clamped into the slider's range; nothing when unknown."""
        if angle_deg is None or not math.isfinite(angle_deg):
            return
        value = round(min(max(angle_deg, slider.min), slider.max), SHOWN_DECIMALS)
        current = slider.value
        if not (isinstance(current, float) and abs(current - value) <= 10.0**-SHOWN_DECIMALS / 2):
            self.ctx.write(slider, value)

    def sync(self, scenario: Scenario) -> None:
        """Show the study's locks and hand orientations."""
        locked = set(locked_dofs(scenario))
        with self.ctx.syncing():
            for joint, box in self.joint_locks.items():
                self.ctx.write(box, all(d in locked for d in self._joints[joint]))
            for part, box in self.part_locks.items():
                self.ctx.write(box, all(d in locked for d in part_dofs(part)))
            for hand, box in self.oriented.items():
                self.ctx.write(box, _oriented(scenario, hand))
        self._show_joint(self.joint.value)

    def show(self, assessment: Assessment, scenario: Scenario) -> None:
        """Show an assessment's angles in the sliders and where the posture came from."""
        self._angles_deg = dict(assessment.posture.angles_deg)
        with self.ctx.syncing():
            for dof, slider in self.sliders.items():
                self._write(slider, self._angles_deg.get(dof))
        self.status.content = status_markdown(assessment, scenario)
        self.sync(scenario)


def _same(dof: str) -> str | None:
    return dof


def _all_locked(scenario: Scenario, dofs: tuple[str, ...]) -> bool:
    locked = locked_dofs(scenario)
    return bool(dofs) and all(d in locked for d in dofs)


def _oriented(scenario: Scenario, hand: str) -> bool:
    target = scenario.task.targets.get(hand)  # type: ignore[call-overload]
    return target is not None and target.orientation_wxyz is not None


def status_markdown(assessment: Assessment, scenario: Scenario) -> str:
    """Where the posture came from and what is locked, in a line or two of markdown."""
    posture = assessment.posture
    locked = locked_dofs(scenario)
    source = {
        "ik": "solved from the targets",
        "predicted": "predicted (least effort) from the targets",
        "stored": "stored, taken as it is",
        "neutral": "neutral (no targets)",
    }.get(posture.source, posture.source)
    text = f"**Posture:** {source}."
    if locked:
        angles: Mapping[str, float] = posture.angles_deg
        held = ", ".join(f"{d} {angles.get(d, float('nan')):.1f}°" for d in locked)
        text += f" Locked: {held}."
    return text
