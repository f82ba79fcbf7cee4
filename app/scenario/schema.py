"""The scenario file: pydantic v2 models, JSON on disk.

Every model rejects unknown fields and non-finite numbers; units are in the field names.
A scenario describes the worker, the task (targets, tool, hand loads, schedule), the
workstation (meshes), the population settings and, optionally, a stored posture.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from fatigue import DEFAULT_R_PER_MIN

SCHEMA_ID = "workstation-designer/scenario/v1"
EFFECTORS = ("right_hand", "left_hand", "right_foot", "left_foot", "head")
Effector = Literal["right_hand", "left_hand", "right_foot", "left_foot", "head"]
Hand = Literal["right_hand", "left_hand"]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Percentile = Annotated[float, Field(ge=0.1, le=99.9, description="percentile, 0.1 to 99.9")]
Position = Annotated[Vec3, Field(description="world position, metres (x forward, y left, z up)")]


class _Strict(BaseModel):
    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True
    )


def _check_quaternion(value: Quat | None) -> Quat | None:
    if value is None:
        return value
    norm = sum(c * c for c in value) ** 0.5
    if not 0.5 < norm < 1.5:
        raise ValueError(f"must be a unit quaternion (w, x, y, z); its norm is {norm:.3g}")
    return value


class WorkerSpec(_Strict):
    """Who does the task."""

    sex: Literal["male", "female"] = "male"
    stature_m: Annotated[float, Field(ge=1.2, le=2.3)] | None = None
    """Stature in metres; give this or ``stature_percentile``."""
    stature_percentile: Percentile | None = None
    """ANSUR II stature percentile of the sex; used when ``stature_m`` is absent (default 50)."""
    mass_kg: Annotated[float, Field(ge=30.0, le=200.0)] | None = None
    """Body mass in kilograms; give this or ``mass_percentile``."""
    mass_percentile: Percentile | None = None
    """ANSUR II mass percentile of the sex; used when ``mass_kg`` is absent (default 50)."""
    age_years: Annotated[float, Field(ge=18.0, le=70.0)] = 35.0
    """Age, years (18 to 70). Strength rows whose source gives an age dependence use it (the
    Harbo et al. 2012 shoulder abduction regression); the other rows are age-independent."""
    strength_percentile: Percentile = 50.0
    """Joint strength percentile of the population (every joint at the same percentile)."""
    fatigue_resistance_percentile: Percentile = 50.0
    """Percentile of the fatigue resistance m = 1/k (higher resists longer)."""
    fatigue_resistance_source: Literal["industrial", "theoretical"] = "industrial"
    """``industrial``: m = 1.32 +- 0.62 min (34 workers, the paper's Case 1);
    ``theoretical``: m = 0.7562 +- 0.4347 min (the paper's fitted value)."""
    recovery_R_per_min: Annotated[float, Field(ge=0.0, le=10.0)] = DEFAULT_R_PER_MIN
    """Recovery rate R, 1/min. The default is an assumption fitted to the paper's Table 2."""

    @model_validator(mode="after")
    def _one_of_each(self) -> WorkerSpec:
        if self.stature_m is not None and self.stature_percentile is not None:
            raise ValueError("give stature_m or stature_percentile, not both")
        if self.mass_kg is not None and self.mass_percentile is not None:
            raise ValueError("give mass_kg or mass_percentile, not both")
        return self


class TargetSpec(_Strict):
    """Where one effector should go."""

    position_m: Position
    orientation_wxyz: Quat | None = None
    """Optional world orientation, quaternion (w, x, y, z)."""
    position_weight: Annotated[float, Field(gt=0.0, le=1e3)] = 1.0
    orientation_weight: Annotated[float, Field(ge=0.0, le=1e3)] = 0.3

    _quat = field_validator("orientation_wxyz")(_check_quaternion)


class ToolSpec(_Strict):
    """A held tool."""

    name: Annotated[str, Field(min_length=1, max_length=80)] = "tool"
    mass_kg: Annotated[float, Field(ge=0.0, le=50.0)]
    com_offset_m: Vec3 = (0.0, 0.0, 0.0)
    """Tool centre of mass relative to the grip, in the hand frame, metres."""
    hand: Hand = "right_hand"
    builtin_mesh: str | None = None
    """Name of a built-in mesh drawn at the grip (display only)."""

    @field_validator("com_offset_m")
    @classmethod
    def _near(cls, value: Vec3) -> Vec3:
        if max(abs(c) for c in value) > 1.0:
            raise ValueError("must lie within 1 m of the grip")
        return value


class HandLoadSpec(_Strict):
    """A force and moment that an effector exerts on the environment (world axes)."""

    effector: Effector = "right_hand"
    force_N: Vec3 = (0.0, 0.0, 0.0)
    moment_Nm: Vec3 = (0.0, 0.0, 0.0)

    @field_validator("force_N")
    @classmethod
    def _force_range(cls, value: Vec3) -> Vec3:
        if sum(c * c for c in value) ** 0.5 > 2000.0:
            raise ValueError("force magnitude must be at most 2000 N")
        return value

    @field_validator("moment_Nm")
    @classmethod
    def _moment_range(cls, value: Vec3) -> Vec3:
        if sum(c * c for c in value) ** 0.5 > 500.0:
            raise ValueError("moment magnitude must be at most 500 N*m")
        return value


Duration = Annotated[float, Field(gt=0.0, le=86400.0, description="seconds, > 0")]
MAX_SCHEDULE_S = 86400.0
"""Longest schedule, seconds (24 h): the fatigue models describe a shift, not a week."""
MAX_CYCLES = 2000
MAX_SEGMENTS = 4000
MAX_WORKER_SEGMENTS = 20_000_000
"""Largest workers x schedule segments of a population run: it holds one capacity per worker
and segment (8 bytes each, a few arrays), so this bounds its memory to about 1 GB."""


def _check_total(total_s: float) -> None:
    if total_s > MAX_SCHEDULE_S:
        raise ValueError(
            f"the schedule lasts {total_s:,.0f} s; at most {MAX_SCHEDULE_S:,.0f} s (24 h) "
            "are allowed"
        )


class CyclesSchedule(_Strict):
    """``n_cycles`` of ``work_s`` at the task load followed by ``rest_s`` of rest."""

    kind: Literal["cycles"] = "cycles"
    n_cycles: Annotated[int, Field(ge=1, le=MAX_CYCLES)]
    work_s: Duration
    rest_s: Annotated[float, Field(ge=0.0, le=86400.0)]

    @model_validator(mode="after")
    def _bounded(self) -> CyclesSchedule:
        _check_total(self.n_cycles * (self.work_s + self.rest_s))
        return self


class ContinuousSchedule(_Strict):
    """The task held without a break for ``duration_s``."""

    kind: Literal["continuous"] = "continuous"
    duration_s: Duration


class SegmentSpec(_Strict):
    """One segment of a custom schedule."""

    kind: Literal["work", "rest"]
    duration_s: Duration
    load_fraction: Annotated[float, Field(gt=0.0, le=2.0)] = 1.0
    """Work only: fraction of the task's load during this segment."""


class SegmentSchedule(_Strict):
    """A custom list of work and rest segments."""

    kind: Literal["segments"] = "segments"
    segments: Annotated[list[SegmentSpec], Field(min_length=1, max_length=MAX_SEGMENTS)]

    @model_validator(mode="after")
    def _bounded(self) -> SegmentSchedule:
        _check_total(sum(g.duration_s for g in self.segments))
        return self


ScheduleSpec = Annotated[
    CyclesSchedule | ContinuousSchedule | SegmentSchedule, Field(discriminator="kind")
]


BvhAxis = Literal["auto", "+x", "-x", "+y", "-y", "+z", "-z"]
BvhLandmark = Literal[
    "neck",
    "head",
    "r_hip",
    "l_hip",
    "r_knee",
    "l_knee",
    "r_ankle",
    "l_ankle",
    "r_toe",
    "l_toe",
    "r_shoulder",
    "l_shoulder",
    "r_elbow",
    "l_elbow",
    "r_wrist",
    "l_wrist",
]
"""Landmarks a BVH joint can mark (``human_model.motion.skeleton.MAPPABLE_LANDMARKS``)."""


class MotionSpec(_Strict):
    """A recorded motion: a joint-angle CSV or a BVH file under the scenario's folder."""

    file: Annotated[str, Field(min_length=1, max_length=500)]
    """Path relative to the scenario file (``.csv``, ``.bvh`` or ``.c3d``); it may not leave the
    folder."""
    units: Literal["deg", "rad"] | None = None
    """CSV angle units when the header does not state them (``<dof>_deg`` / ``<dof>_rad``)."""
    limits: Literal["clamp", "refuse"] = "clamp"
    """CSV angles outside the joint limits: clamp with a warning, or refuse the file."""
    bvh_units: Literal["auto", "cm", "m", "mm", "inch", "cmu"] = "auto"
    """BVH length unit (``auto``: the unit giving the captured subject a height of 1.0-2.2 m;
    ``cmu`` is the CMU ASF unit, 0.0254 / 0.45 m)."""
    up_axis: BvhAxis = "auto"
    """BVH file axis pointing up (``auto``: the spine points up, the feet are lowest)."""
    forward_axis: BvhAxis = "auto"
    """BVH file axis the subject faces in the rest pose (``auto``: where the toes point)."""
    drop_rest_frames: Literal["auto", "none"] | Annotated[int, Field(ge=0, le=1000)] = "auto"
    """Leading T-pose/rest frames: ``auto`` drops a detected one (CMU's frame 0), ``none``
    keeps every frame, a number drops that many."""
    landmark_map: Annotated[
        dict[BvhLandmark, Annotated[str, Field(min_length=1, max_length=200)]], Field(max_length=20)
    ] = Field(default_factory=dict)
    """Our landmark (e.g. ``r_shoulder``) to the BVH file's joint name; overrides the guess."""
    marker_map: Annotated[
        dict[
            Annotated[str, Field(min_length=2, max_length=8)],
            Annotated[str, Field(min_length=1, max_length=200)],
        ],
        Field(max_length=40),
    ] = Field(default_factory=dict)
    """C3D: our marker name (Plug-in Gait, e.g. ``LASI``) to the file's label."""
    filter_hz: Annotated[float, Field(gt=0.0, le=100.0)] | None = 6.0
    """Low-pass cut-off (zero-lag 4th-order Butterworth) of the joint angles before the
    quasi-static check differentiates them; ``null`` for none."""
    n_cycles: Annotated[int, Field(ge=1, le=1000)] = 1
    """How many times the recorded task repeats."""
    rest_s: Annotated[float, Field(ge=0.0, le=86400.0)] = 0.0
    """Rest between repetitions, seconds."""


PostureMode = Literal["dls", "predict"]
"""``dls``: the damped-least-squares posture closest to neutral; ``predict``: from that posture,
the least-effort posture with the same targets met (``human_model.ik.predict_posture``)."""
ScoredSide = Literal["right", "left"]


class PredictionWeightsSpec(_Strict):
    """Weights of the posture prediction's cost ``effort E + discomfort D + balance B``.

    The defaults are :class:`human_model.effort.PredictionWeights`' (docs/posture-prediction.md
    explains them); a test keeps the two equal.
    """

    effort: Annotated[float, Field(ge=0.0, le=100.0)] = 1.0
    """Weight of the effort term (sum of squared relative joint loads)."""
    discomfort: Annotated[float, Field(ge=0.0, le=100.0)] = 0.1
    """Weight of the discomfort term (distance from neutral, joint-limit penalty)."""
    balance: Annotated[float, Field(ge=0.0, le=100.0)] = 0.5
    """Weight of the balance term (centre of pressure away from the support centre)."""

    @model_validator(mode="after")
    def _not_all_zero(self) -> PredictionWeightsSpec:
        if self.effort + self.discomfort + self.balance <= 0.0:
            raise ValueError("at least one of effort, discomfort, balance must be > 0")
        return self


class ObservationSpec(_Strict):
    """What RULA and REBA need that the posture cannot show (an observer's calls).

    RULA's muscle-use score and load pattern follow from ``static_posture``,
    ``repeated_actions`` and ``shock`` (McAtamney & Corlett 1993: "mainly static, e.g. held for
    longer than 1 minute, or repeated more than 4 times a minute"); REBA's activity score adds
    one for each of ``static_posture``, ``repeated_actions`` and ``rapid_changes``.
    """

    static_posture: bool | None = None
    """A body part is held for longer than 1 min. ``None``: read from the schedule (the
    longest uninterrupted work is longer than 60 s)."""
    repeated_actions: bool = False
    """Small-range actions repeated more than 4 times a minute."""
    rapid_changes: bool = False
    """REBA: rapid large-range changes of posture or an unstable base."""
    shock: bool = False
    """Shock or a rapid build-up of force (RULA force/load 3; REBA load +1)."""
    coupling: Literal["good", "fair", "poor", "unacceptable"] = "good"
    """REBA hand-to-load coupling: good (well-fitting handle, power grip), fair, poor,
    unacceptable (awkward, unsafe, no handles)."""
    arm_supported_or_leaning: bool = False
    """The arm is supported or the worker leans (RULA and REBA upper arm -1)."""
    legs_and_feet_supported: bool | None = None
    """RULA legs: supported with the weight evenly balanced. ``None``: read from the posture
    (both feet on the floor and the centre of mass over them)."""
    load_kg: Annotated[float, Field(ge=0.0, le=500.0)] | None = None
    """Load or force the scores use, kilograms. ``None``: derived from the task, the tool's
    mass plus the magnitude of every hand's hand-load force divided by g = 9.80665 m/s^2."""
    side: ScoredSide | None = None
    """Arm that ``scores.rula`` and ``scores.reba`` describe. ``None``: the tool's hand, else
    the hand with the largest hand-load force, else the arm whose shoulder is more loaded."""


class LiftingSpec(_Strict):
    """A lifting task for the revised NIOSH lifting equation (Waters et al. 1993).

    H and V are read from the assessed posture (``human_model.scores.niosh_geometry``) unless
    given; D, A, the frequency, the duration and the coupling describe the task.
    """

    load_kg: Annotated[float, Field(ge=0.0, le=500.0)] | None = None
    """Mass lifted, kilograms. ``None``: the tool's mass (the task needs a tool then)."""
    vertical_travel_m: Annotated[float, Field(ge=0.0, le=2.5)] = 0.25
    """D: vertical travel between origin and destination, metres (DM = 1 up to 0.25 m)."""
    asymmetry_deg: Annotated[float, Field(ge=0.0, le=180.0)] = 0.0
    """A: asymmetry angle of the load from the mid-sagittal plane, degrees."""
    frequency_per_min: Annotated[float, Field(ge=0.0, le=100.0)] = 0.2
    """Lifts per minute, averaged over 15 min (0.2 and below: the 0.2 row of Table 5)."""
    duration: Literal["short", "moderate", "long"] = "short"
    """Work duration: short (<= 1 h), moderate (<= 2 h) or long (<= 8 h)."""
    coupling: Literal["good", "fair", "poor"] = "good"
    """Hand-to-object coupling (NIOSH Table 7); CM uses the V of the assessed end."""
    constants: Literal["metric", "us"] = "metric"
    """Form of the equation: ``metric`` (LC 23 kg, HM = 25/H in cm) or ``us`` (LC 51 lb,
    HM = 10/H in inches, as the manual's worksheets and examples), on the same metric inputs."""
    horizontal_m: Annotated[float, Field(ge=0.0, le=1.5)] | None = None
    """H: hands' midpoint from the midpoint between the ankles, on the floor, metres.
    ``None``: from the posture."""
    vertical_m: Annotated[float, Field(ge=0.0, le=2.5)] | None = None
    """V: height of the hands above the floor, metres. ``None``: from the posture."""
    origin_vertical_m: Annotated[float, Field(ge=0.0, le=2.5)] | None = None
    """V at the origin of the lift, metres: selects the V < 75 cm column of the frequency
    table (the coupling multiplier uses V, this end's own height). ``None``: V."""


class TaskSpec(_Strict):
    """What the worker does."""

    targets: dict[Effector, TargetSpec] = Field(default_factory=dict)
    """Effector targets the IK solves for (effectors without one keep their place)."""
    tool: ToolSpec | None = None
    hand_loads: Annotated[list[HandLoadSpec], Field(max_length=10)] = Field(default_factory=list)
    schedule: ScheduleSpec = Field(
        default_factory=lambda: CyclesSchedule(n_cycles=5, work_s=60.0, rest_s=30.0)
    )
    motion: MotionSpec | None = None
    """A recorded motion that ``analyze`` assesses over time (the targets still give the
    static assessment)."""
    posture_mode: PostureMode = "dls"
    """How the posture is solved from the targets: ``dls`` (closest posture) or ``predict``
    (least effort with the targets kept; compared with ``dls`` in the assessment)."""
    prediction_weights: PredictionWeightsSpec = Field(default_factory=PredictionWeightsSpec)
    """Cost weights of the ``predict`` mode."""
    observation: ObservationSpec = Field(default_factory=ObservationSpec)
    """RULA and REBA inputs the posture cannot show."""
    lifting: LiftingSpec | None = None
    """A lifting task: the NIOSH lifting equation is evaluated (None: not a lifting task)."""

    @model_validator(mode="after")
    def _lifting_has_a_load(self) -> TaskSpec:
        if self.lifting is not None and self.lifting.load_kg is None and self.tool is None:
            raise ValueError(
                "lifting.load_kg is required when the task has no tool (it defaults to the "
                "tool's mass)"
            )
        return self


LengthUnit = Literal["m", "cm", "mm", "in", "ft"]
UpAxis = Literal["z", "y"]


class MeshObjectSpec(_Strict):
    """One workstation object: a built-in mesh or a mesh file under the scenario's folder."""

    name: Annotated[str, Field(min_length=1, max_length=80, pattern=r"^[A-Za-z0-9_\- .]+$")]
    builtin: str | None = None
    file: str | None = None
    """Path relative to the scenario file; it may not leave the scenario's folder."""
    position_m: Position = (0.0, 0.0, 0.0)
    orientation_wxyz: Quat = (1.0, 0.0, 0.0, 0.0)
    scale: Annotated[float, Field(gt=0.0, le=100.0)] = 1.0
    color_rgb: tuple[
        Annotated[int, Field(ge=0, le=255)],
        Annotated[int, Field(ge=0, le=255)],
        Annotated[int, Field(ge=0, le=255)],
    ] = (180, 180, 185)
    units: Literal["auto", "m", "cm", "mm", "in", "ft"] = "auto"
    """Length unit of the file's numbers. ``auto``: what the file says (STEP, 3MF, glTF), else
    its name's hint (``part.unitsmm.stl``), else the unit that makes it about a metre across."""
    resolved_units: LengthUnit | None = None
    """The unit an ``auto`` import chose, stored so that a reload gives the same size."""
    up: Literal["auto", "z", "y"] = "auto"
    """The file's up axis. ``auto``: glTF and OBJ are Y-up (turned Z-up), others Z-up."""
    resolved_up: UpAxis | None = None
    """The up axis an ``auto`` import chose."""
    hidden_parts: Annotated[
        tuple[Annotated[str, Field(min_length=1, max_length=80)], ...], Field(max_length=200)
    ] = ()
    """Names of the file's parts that are not drawn (nor picked)."""

    _quat = field_validator("orientation_wxyz")(_check_quaternion)

    @model_validator(mode="after")
    def _exactly_one_source(self) -> MeshObjectSpec:
        if (self.builtin is None) == (self.file is None):
            raise ValueError("give exactly one of builtin or file")
        return self

    @property
    def import_units(self) -> str:
        """The unit to import with: the given one, else the stored decision, else ``auto``."""
        if self.units != "auto":
            return self.units
        return self.resolved_units or "auto"

    @property
    def import_up(self) -> str:
        """The up axis to import with: the given one, else the stored decision, else ``auto``."""
        if self.up != "auto":
            return self.up
        return self.resolved_up or "auto"


class WorkstationSpec(_Strict):
    """The objects around the worker."""

    objects: Annotated[list[MeshObjectSpec], Field(max_length=200)] = Field(default_factory=list)


class PopulationSpec(_Strict):
    """Population analysis settings."""

    n_workers: Annotated[int, Field(ge=10, le=1_000_000)] = 10_000
    seed: Annotated[int, Field(ge=0, le=2**32 - 1)] = 0
    subgroups: bool = True
    """Compute the 81-subgroup worker-selection table (height, weight, strength, m)."""
    joint: Annotated[str, Field(pattern=r"^[a-z_]+$", max_length=40)] | None = None
    """Anatomical joint the population analysis follows (e.g. ``r_shoulder``); by default the
    most loaded one."""


class PostureSpec(_Strict):
    """A stored posture: joint angles in degrees, the pelvis placement, and locked joints.

    With ``solve_targets`` false (the default) the angles are the posture and the task's
    targets are not solved. With it true (what the designer's Posture panel saves) the IK meets
    the task's targets starting from these angles, holding the ``locked_dofs`` exactly at
    theirs and moving the others (``human_model.ik.IKOptions.locked_dofs``).
    """

    angles_deg: dict[str, float] = Field(default_factory=dict)
    """DOF name to angle in degrees; DOF not listed take their neutral angle."""
    pelvis_position_m: Vec3 | None = None
    pelvis_orientation_wxyz: Quat | None = None
    solve_targets: bool = False
    """Solve the task's targets from this posture (True) or take it as it is (False)."""
    locked_dofs: Annotated[
        list[Annotated[str, Field(pattern=r"^[a-z0-9_]+$", max_length=40)]],
        Field(max_length=100),
    ] = Field(default_factory=list)
    """DOF the IK holds at their angle in ``angles_deg`` (each must be listed there)."""

    @model_validator(mode="after")
    def _locked_are_listed(self) -> PostureSpec:
        missing = [name for name in self.locked_dofs if name not in self.angles_deg]
        if missing:
            raise ValueError(
                f"locked_dofs: {missing[0]!r} has no angle in angles_deg; a locked DOF is held "
                "at its stored angle, so list it there"
            )
        return self

    _quat = field_validator("pelvis_orientation_wxyz")(_check_quaternion)


class StrengthTableSpec(_Strict):
    """A user strength table: CSV files in the built-in strength tables' columns.

    The columns are those of ``assets/data/joint_strength.csv`` and
    ``joint_strength_curves.csv`` (e.g. a company's own measurements). Checked with the built-in table's rules when the scenario is loaded; results say
    ``strength: user table NAME``.
    """

    name: Annotated[str, Field(min_length=1, max_length=80, pattern=r"^[A-Za-z0-9_\- .]+$")]
    """What results call the table (``strength: user table NAME``)."""
    file: Annotated[str, Field(min_length=1, max_length=500)]
    """Strength rows CSV, relative to the scenario file; it may not leave the folder."""
    curves_file: Annotated[str, Field(min_length=1, max_length=500)] | None = None
    """Curve points CSV (needed for ``table`` rows and angle-shaped regression rows)."""

    @field_validator("name")
    @classmethod
    def _not_builtin(cls, value: str) -> str:
        if value.strip() == "built-in":
            raise ValueError("'built-in' names the shipped table; choose another name")
        return value


class Scenario(_Strict):
    """A complete study: worker, task, workstation, population and an optional posture."""

    schema_id: Literal["workstation-designer/scenario/v1"] = Field(
        "workstation-designer/scenario/v1", alias="schema"
    )
    name: Annotated[str, Field(min_length=1, max_length=200)]
    description: Annotated[str, Field(max_length=5000)] = ""
    worker: WorkerSpec = Field(default_factory=WorkerSpec)
    task: TaskSpec = Field(default_factory=TaskSpec)
    workstation: WorkstationSpec = Field(default_factory=WorkstationSpec)
    population: PopulationSpec = Field(default_factory=PopulationSpec)
    posture: PostureSpec | None = None
    strength_table: StrengthTableSpec | None = None
    """A user strength table to use instead of the built-in one (``None``: built-in)."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        allow_inf_nan=False,
        validate_default=True,
        populate_by_name=True,
    )

    @model_validator(mode="after")
    def _population_fits(self) -> Scenario:
        schedule = self.task.schedule
        n_segments = {"cycles": 2 * getattr(schedule, "n_cycles", 1), "continuous": 1}.get(
            schedule.kind, len(getattr(schedule, "segments", ()))
        )
        if self.population.n_workers * n_segments > MAX_WORKER_SEGMENTS:
            raise ValueError(
                f"population.n_workers ({self.population.n_workers:,}) x schedule segments "
                f"({n_segments:,}) is more than {MAX_WORKER_SEGMENTS:,}: lower n_workers or "
                "the number of cycles"
            )
        return self
