"""The population stage of :func:`app.pipeline.assess`: the 3 x 3 torque grid and the Monte Carlo.

The governing DOF (the most loaded one, or the most loaded of ``population.joint``) is
loaded again on nine bodies, the stature-mass grid of the worker's sex, each posed in the
task's mode; :func:`app.pipeline.population.population_result` interpolates that grid over
the sampled workers and the 81 subgroups.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from app.scenario.schema import Scenario
from fatigue import TruncatedNormal
from human_model import Anthropometry, HumanModel
from human_model.dynamics import HandLoad, generalized_static_torques, static_analysis
from human_model.loads import place_loads
from human_model.model import BASE_NQ, BASE_NV
from human_model.strength import JointStrengthModel

from .population import TorqueGrid, body_strength_scale, grid_anthropometries, population_result
from .posture import IK_OPTIONS, UNREACHED_M, ResolvedPosture, resolve_posture
from .prediction import predicts, resolve_task_posture
from .records import DofResult, PopulationResult
from .worker_profile import ResolvedWorker, human_for

GRID_IK_OPTIONS = replace(IK_OPTIONS, position_tolerance_m=1e-3, orientation_tolerance_rad=1e-2)
"""The population grid's IK: 1 mm is plenty for a torque (it changes by far less than 0.1 %)."""


class PopulationJointError(ValueError):
    """``population.joint`` names no anatomical joint of the model."""


def population_dof(
    rows: Sequence[DofResult], critical: Sequence[DofResult], joint: str | None
) -> DofResult:
    """The row the population is run on: the top critical row, or the most loaded of ``joint``.

    Raises:
        PopulationJointError: ``joint`` is not one of the rows' groups.
    """
    if joint is None:
        return critical[0]
    in_group = [r for r in rows if r.group == joint]
    if not in_group:
        groups = sorted({r.group for r in rows})
        raise PopulationJointError(
            f"population.joint {joint!r} is not a joint; joints are {', '.join(groups)}"
        )
    return max(in_group, key=lambda r: r.relative_load)


def population_stage(
    scenario: Scenario,
    q: np.ndarray,
    rows: Sequence[DofResult],
    critical: Sequence[DofResult],
    loads: list[HandLoad],
    worker: ResolvedWorker,
    strength_model: JointStrengthModel,
) -> tuple[PopulationResult, TorqueGrid]:
    """The population result of the governing DOF, and the torque grid it was read from.

    Raises:
        PopulationJointError: ``scenario.population.joint`` is not a joint.
    """
    return _population_stage(
        scenario, q, rows, critical, loads, worker, strength_model, torque_grid, reference=False
    )


def population_stage_reference(
    scenario: Scenario,
    q: np.ndarray,
    rows: Sequence[DofResult],
    critical: Sequence[DofResult],
    loads: list[HandLoad],
    worker: ResolvedWorker,
    strength_model: JointStrengthModel,
) -> tuple[PopulationResult, TorqueGrid]:
    """:func:`population_stage` by the reference paths (tests and benchmarks).

    The grid by :func:`torque_grid_reference`, the Monte Carlo by
    :func:`fatigue.monte_carlo_reference`.
    """
    return _population_stage(
        scenario,
        q,
        rows,
        critical,
        loads,
        worker,
        strength_model,
        torque_grid_reference,
        reference=True,
    )


def _population_stage(
    scenario: Scenario,
    q: np.ndarray,
    rows: Sequence[DofResult],
    critical: Sequence[DofResult],
    loads: list[HandLoad],
    worker: ResolvedWorker,
    strength_model: JointStrengthModel,
    grid_of: Callable[..., TorqueGrid],
    *,
    reference: bool,
) -> tuple[PopulationResult, TorqueGrid]:
    top = population_dof(rows, critical, scenario.population.joint)
    grid = grid_of(scenario, q, top.name, loads, worker)
    strength = TruncatedNormal(top.strength_mean_Nm, top.strength_sd_Nm)
    population = population_result(
        grid,
        top.group,
        top.name,
        strength,
        worker.fatigue_resistance,
        worker.R_per_min,
        scenario.task.schedule,
        scenario.population,
        worker.age_years,
        body_strength_scale(strength_model, top.name, top.torque_Nm),
        reference=reference,
    )
    return population, grid


def torque_grid(
    scenario: Scenario,
    worker_q: np.ndarray,
    dof: str,
    loads: list[HandLoad],
    worker: ResolvedWorker,
) -> TorqueGrid:
    """Torques of ``dof`` for the 3 x 3 stature-mass grid, each body posed in the task's mode.

    In ``predict`` mode each grid body's posture is predicted too, with its own strength model
    at the worker's strength z-score. Each torque is read from
    :func:`human_model.dynamics.generalized_static_torques` on the posture's snapshot (the
    statics :func:`~human_model.dynamics.static_analysis` runs, without its balance and
    low-back outputs, which the grid does not use): equal to :func:`torque_grid_reference`.
    """
    return _torque_grid(scenario, worker_q, dof, loads, worker, grid_torque_Nm)


def torque_grid_reference(
    scenario: Scenario,
    worker_q: np.ndarray,
    dof: str,
    loads: list[HandLoad],
    worker: ResolvedWorker,
) -> TorqueGrid:
    """:func:`torque_grid` with the full :func:`~human_model.dynamics.static_analysis` per body.

    The reference the fast path is tested and benchmarked against.
    """
    return _torque_grid(scenario, worker_q, dof, loads, worker, grid_torque_reference_Nm)


GridTorque = Callable[[HumanModel, ResolvedPosture, Sequence[HandLoad], str], float]
"""``|torque|`` (N*m) of one DOF of a posed grid body under the loads."""


def grid_torque_Nm(
    human: HumanModel, posture: ResolvedPosture, loads: Sequence[HandLoad], dof: str
) -> float:
    """``|tau_dof|`` from :func:`~human_model.dynamics.generalized_static_torques` (feet support).

    The loads are placed one per group, as :func:`~human_model.dynamics.static_analysis`
    places them, so the torque is bit for bit the one it reports.
    """
    placed = place_loads(human, loads)
    statics = generalized_static_torques(
        human, posture.snapshot, [(p,) for p in placed], "feet", human.thread_data()
    )
    return abs(float(statics.tau_Nm[BASE_NV + human.dof_names.index(dof)]))


def grid_torque_reference_Nm(
    human: HumanModel, posture: ResolvedPosture, loads: Sequence[HandLoad], dof: str
) -> float:
    """``|tau_dof|`` from the full :func:`~human_model.dynamics.static_analysis`."""
    static = static_analysis(human, posture.snapshot, loads, data=human.thread_data())
    return abs(static.torques[dof])


def _torque_grid(
    scenario: Scenario,
    worker_q: np.ndarray,
    dof: str,
    loads: list[HandLoad],
    worker: ResolvedWorker,
    torque_of: GridTorque,
) -> TorqueGrid:
    sex = scenario.worker.sex
    grid = grid_anthropometries(sex)
    torque = np.zeros((3, 3))
    reach = np.ones((3, 3), dtype=bool)
    for (i, j), posture in grid_postures(scenario, grid, worker_q, loads, worker).items():
        if posture.ik is not None:
            reach[i, j] = posture.ik.position_error_m <= UNREACHED_M
        torque[i, j] = torque_of(human_for(grid[i][j]), posture, loads, dof)
    return TorqueGrid(
        sex=sex,
        stature_m=np.array([row[0].stature_m for row in grid]),
        mass_kg=np.array([a.mass_kg for a in grid[0]]),
        torque_Nm=torque,
        reach_ok=reach,
    )


def grid_postures(
    scenario: Scenario,
    grid: list[list[Anthropometry]],
    worker_q: np.ndarray,
    loads: list[HandLoad],
    worker: ResolvedWorker,
) -> dict[tuple[int, int], ResolvedPosture]:
    """The posture of each grid body in the task's mode.

    Lengths depend on stature only, so the mean-mass body of a stature level warm-starts the
    light and heavy ones (their postures differ only through the balance target). DLS postures
    are solved one body at a time: with the IK reusing its problem setup across solves of one
    shape, that is faster than one batch of the nine (2.6 against 3.2 ms) and gives the same
    postures (batches equal single solves).
    """
    humans = [[human_for(a) for a in row] for row in grid]
    out: dict[tuple[int, int], ResolvedPosture] = {}
    task, stored = scenario.task, scenario.posture
    solved = stored is None or stored.solve_targets
    if solved and task.targets and not predicts(task, stored):
        for i, bodies in enumerate(humans):
            mid = resolve_posture(
                bodies[1], task, stored, scaled_start(bodies[1], worker_q), loads, GRID_IK_OPTIONS
            )
            out[(i, 1)] = mid
            for j in (0, 2):
                out[(i, j)] = resolve_posture(
                    bodies[j], task, stored, mid.q, loads, GRID_IK_OPTIONS
                )
        return out
    for i, row in enumerate(grid):
        previous: np.ndarray | None = None
        for j in (1, 0, 2):
            human = humans[i][j]
            start = scaled_start(human, worker_q) if previous is None else previous
            out[(i, j)] = resolve_task_posture(
                human,
                task,
                stored,
                strength=worker.strength_model(row[j]),
                strength_z=worker.strength_z,
                q_start=start,
                loads=loads,
                ik_options=GRID_IK_OPTIONS,
            )
            previous = out[(i, j)].q
    return out


def scaled_start(human: HumanModel, q: np.ndarray) -> np.ndarray:
    """Warm start for another body: the same angles, the pelvis at that body's neutral height."""
    start = human.q_neutral()
    start[BASE_NQ:] = q[BASE_NQ:]
    start[3:BASE_NQ] = q[3:BASE_NQ]
    start[:2] = q[:2]
    return start
