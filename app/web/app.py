"""The workstation designer: composition of state, assessment runner, scene and panels, and the server.

Every browser sees and edits the same study (shared scene and GUI); each keeps its own
camera. Gizmo and GUI callbacks only validate, record the new study and wake the
assessment runner; the runner publishes each result in one atomic scene + GUI update.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Collection
from pathlib import Path

import viser

from app.pipeline import Assessment
from app.scenario import LoadedScenario, Scenario, ScenarioError, load_scenario
from app.scenario.io import MAX_SCENARIO_BYTES
from app.warm_up import compile_kernels
from human_model.skeleton import dof_specs
from human_model.strength import StrengthTables

from .assessment_runner import AssessmentRunner, Request, Result, joint_curve
from .blas import limit_blas_threads
from .edits import InvalidEditError, target_of, with_gizmo_pose
from .formatting import summary_markdown
from .gizmo_events import GizmoPose
from .panels.common import EditContext
from .panels.compare_panel import ComparePanel
from .panels.fatigue_panel import FatiguePanel
from .panels.motion_panel import MotionPanel
from .panels.optimise_panel import OptimisePanel
from .panels.population_panel import PopulationPanel
from .panels.posture_panel import PosturePanel
from .panels.results_panel import ResultsPanel
from .panels.study_panel import StudyPanel
from .panels.task_panel import TaskPanel
from .panels.view_panel import ViewPanel
from .panels.whatif_panel import VARIABLES, WhatIfPanel
from .panels.worker_panel import WorkerPanel
from .panels.workstation_panel import WorkstationPanel
from .render_quality import RenderQualityPanel
from .scene import GIZMO_SCALE, DesignerScene
from .security import (
    guard_gui_updates,
    install_origin_check,
    limit_uploads,
    remove_share_tunnel,
    warn_if_exposed,
)
from .state import Change, StudyState
from .studies import StudyFileError, StudyStore
from .timeline import MAX_MOTION_BYTES
from .uploads import MAX_UPLOAD_BYTES
from .viser_internals import check_viser_internals, route_callbacks

log = logging.getLogger(__name__)

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "assets" / "scenarios" / "drilling.json"
PRESENTATION_FONT_SCALE = 2.0


class DesignerApp:
    """One study shared by every browser connected to ``server``.

    Args:
        server: A started viser server (locked down by :func:`run_server`).
        scenario: The study to start with (already resumed from the autosave if any).
        store: The studies folder.
        initial: The study ``Reset`` returns to.
        strength_tables: The user strength table ``scenario`` names, as loaded with it
            (``None``: it names none).
        initial_strength_tables: The user strength table ``initial`` names.
    """

    def __init__(
        self,
        server: viser.ViserServer,
        scenario: Scenario,
        store: StudyStore,
        initial: Scenario,
        *,
        strength_tables: StrengthTables | None = None,
        initial_strength_tables: StrengthTables | None = None,
    ) -> None:
        self.server = server
        self.store = store
        self.state = StudyState(scenario, strength_tables)
        self.latest: Result | None = None
        """The newest published result."""
        self.latest_full: Result | None = None
        """The newest result with the population."""
        self._results = threading.Condition()
        self.results_published = 0
        self._result_listeners: list[Callable[[Result], None]] = []
        self.ctx = EditContext(self.state, self.notify, inform=self.inform)
        route_callbacks(server, self.ctx.callbacks)  # before any browser connects
        self._resync_lock = threading.RLock()
        self.scene = DesignerScene(server, store.studies_dir, self.select_joint)
        gui = server.gui
        # configure_theme resets every theme field: keep the share button hidden here too
        gui.configure_theme(control_width="medium", show_share_button=False)
        self.summary = gui.add_markdown("**Workstation Designer**: solving…")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Worker"):
            self.worker_panel = WorkerPanel(gui, self.ctx)
        with tabs.add_tab("Task"):
            self.task_panel = TaskPanel(gui, self.ctx)
            with gui.add_folder("Workstation"):
                self.workstation_panel = WorkstationPanel(
                    gui,
                    server.scene,
                    self.ctx,
                    GIZMO_SCALE * 1.5,
                    self.scene.workstation,
                    store.studies_dir,
                )
        with tabs.add_tab("Posture"):
            self.posture_panel = PosturePanel(gui, self.ctx, self.latest_assessment)
        with tabs.add_tab("Results"):
            self.results_panel = ResultsPanel(gui)
        with tabs.add_tab("Fatigue"):
            joints = sorted({s.group for s in dof_specs()})
            self.fatigue_panel = FatiguePanel(gui, joints, self.select_joint)
        with tabs.add_tab("Motion"):
            self.motion_panel = MotionPanel(
                gui, server, self.ctx, self.scene, store.studies_dir, self._task_posture
            )
        with tabs.add_tab("Population"):
            self.population_panel = PopulationPanel(gui)
        with tabs.add_tab("Compare"):
            self.compare_panel = ComparePanel(gui, self.ctx, store, lambda: self.latest_full)
        with tabs.add_tab("What-if"):
            self.whatif_panel = WhatIfPanel(gui, server.scene, self.ctx)
            self.optimise_panel = OptimisePanel(
                gui, self.ctx, VARIABLES, store.studies_dir / "optimise"
            )
        with tabs.add_tab("Study"):
            self.study_panel = StudyPanel(
                gui,
                self.ctx,
                store,
                initial,
                initial_strength_tables,
                self.latest_assessment,
                self.download,
                self.workstation_panel.select,
            )
            self.presentation = gui.add_checkbox("Presentation mode", initial_value=False)
            self.presentation.on_update(self._presentation)
        with tabs.add_tab("View"):
            overlays = self.scene.overlays
            self.view_panel = ViewPanel(gui, lambda: overlays.placements, overlays.reach)
        for effector, gizmo in self.scene.gizmos.items():
            gizmo.on_update(self.ctx.gizmo_events.wrap(self._gizmo_callback(effector)))
        self.runner = AssessmentRunner(self._on_result)
        self.state.subscribe(self._on_change)
        self.render_quality = RenderQualityPanel(server)
        """Each browser's rendering quality (its own ``Rendering`` folder)."""
        server.on_client_connect(self._on_connect)
        self.runner.submit(
            Request(scenario, self.state.version, live=False, strength_tables=strength_tables)
        )
        self.motion_panel.load_study_motion()

    # -------------------------------------------------------------- helpers
    def notify(self, client: viser.ClientHandle | None, title: str, body: str) -> None:
        """A notification to one browser, or to every browser when ``client`` is None."""
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            c.add_notification(title, body, color="red", auto_close_seconds=10.0)

    def inform(self, client: viser.ClientHandle | None, title: str, body: str) -> None:
        """A blue notification (news, not an error) to one browser or to every browser."""
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            c.add_notification(title, body, color="blue", auto_close_seconds=15.0)

    def download(self, client: viser.ClientHandle | None, name: str, content: bytes) -> None:
        """Send a file to the browser that asked (or to every browser)."""
        if client is not None:
            client.send_file_download(name, content)
        else:
            self.server.send_file_download(name, content)

    def latest_assessment(self) -> Assessment | None:
        """The newest assessment (the full one when it is up to date)."""
        result = self.latest
        return None if result is None else result.assessment

    def wait_for_version(self, version: int, timeout_s: float, population: bool = False) -> Result:
        """Block until a result for ``version`` or newer is published (tests, benchmarks).

        Raises:
            TimeoutError: None arrived in time.
        """

        def ready() -> bool:
            r = self.latest_full if population else self.latest
            return r is not None and r.request.version >= version

        with self._results:
            if not self._results.wait_for(ready, timeout=timeout_s):
                raise TimeoutError(f"no result for study version {version} in {timeout_s} s")
            r = self.latest_full if population else self.latest
            assert r is not None
            return r

    def subscribe_results(self, listener: Callable[[Result], None]) -> None:
        """Call ``listener`` with each result once it is shown and flushed to the browsers.

        It runs in the assessment runner's thread (the benchmark times the publish with it).
        """
        self._result_listeners.append(listener)

    def resync(self, previous: Scenario | None = None) -> None:
        """Show the current study in the GUI inputs and gizmos.

        Only what changed since ``previous`` is written (everything when None).
        """
        # Listeners of two quick edits run on two threads: one lock, and the study read inside
        # it, so the last resync always shows the newest study (a stale one could otherwise
        # write an older input's ``disabled`` state after a newer one).
        with self._resync_lock:
            scenario = self.state.scenario
            self.worker_panel.sync(scenario, previous)
            self.task_panel.sync(scenario, previous)
            for effector, gizmo in self.scene.gizmos.items():
                target = target_of(scenario, effector)
                if target is None or effector in self.scene.dragging:
                    continue
                old = None if previous is None else target_of(previous, effector)
                if old is None or old.position_m != target.position_m:
                    gizmo.position = target.position_m
            self.workstation_panel.sync(scenario)
            self.posture_panel.sync(scenario)

    # ------------------------------------------------------------ callbacks
    def _gizmo_callback(self, effector: str):  # noqa: ANN202 - viser callback factory
        def callback(event: viser.TransformControlsEvent, pose: GizmoPose) -> None:
            phase = pose.phase
            if phase == "start":
                self.scene.dragging.add(effector)
            elif phase == "end":
                self.scene.dragging.discard(effector)
            position, wxyz = pose.position_m, pose.wxyz
            try:
                self.state.update(
                    lambda s: with_gizmo_pose(s, effector, position, wxyz),
                    f"gizmo:{effector}",
                    live=phase != "end",
                )
            except InvalidEditError as exc:
                self.notify(event.client, "Target not accepted", str(exc))

        return callback

    def _presentation(self, _event: viser.GuiEvent) -> None:
        on = bool(self.presentation.value)
        self.scene.set_font_scale(PRESENTATION_FONT_SCALE if on else 1.0)
        if on:
            self.server.gui.main_panel.minimize()
        else:
            self.server.gui.main_panel.expand()

    def select_joint(self, joint: str | None) -> None:
        """Show ``joint``'s fatigue curves (None: the most loaded joint)."""
        if self.ctx.is_syncing():  # fired by our own write to the joint selector below
            return
        self.state.selected_joint = joint
        self.posture_panel.select(joint)
        with self.ctx.syncing():
            value = joint if joint is not None else "most loaded"
            if (
                value in self.fatigue_panel.joint.options
                and self.fatigue_panel.joint.value != value
            ):
                self.fatigue_panel.joint.value = value  # type: ignore[misc]
        result = self.latest
        if result is not None and result.assessment is not None:
            self._show_fatigue(result.assessment, result.request.scenario)

    def _task_posture(self) -> None:
        """Pose the human from the newest assessment again (after a recorded motion)."""
        result = self.latest
        if result is not None and result.assessment is not None:
            with self.server.atomic():
                self.scene.show(result.assessment, result.request.scenario)
            self.server.flush()

    def _on_connect(self, client: viser.ClientHandle) -> None:
        # The shared scene and GUI are replayed to the new browser by viser; only say hello.
        client.add_notification(
            "Workstation Designer",
            "Drag a gizmo to move a hand or foot; every browser shares this study.",
            auto_close_seconds=4.0,
        )
        self.render_quality.on_connect(client)

    def _on_change(self, change: Change) -> None:
        if not change.live:  # mid-drag poses are not saved; the drag's end is
            self.store.schedule_autosave(change.scenario)
        self.runner.submit(
            Request(change.scenario, change.version, change.live, change.strength_tables)
        )
        if not change.source.startswith("gizmo"):
            self.resync(change.previous)
        if change.previous is None:  # a loaded or reset study brings its own recording
            self.motion_panel.sync(change.scenario)
        if not change.live:
            self.population_panel.pending()

    def _show_fatigue(self, assessment: Assessment, scenario: Scenario) -> None:
        try:
            joint = joint_curve(assessment, scenario, self.state.selected_joint)
        except KeyError:
            if not assessment.joints:
                return
            joint = assessment.joints[0]
        self.fatigue_panel.show(joint)

    def _on_result(self, result: Result) -> None:
        if result.assessment is None:
            self.notify(None, "Assessment failed", result.error or "unknown error")
            return
        a = result.assessment
        scenario = result.request.scenario
        with self.server.atomic():
            problems = self.scene.show(a, scenario)
            pending = not result.with_population and not result.request.live
            self.summary.content = summary_markdown(a, result.solve_ms, pending)
            self.results_panel.show(a)
            self._show_fatigue(a, scenario)
            if not result.request.live:  # a drag never changes the worker
                self.worker_panel.show(a, scenario)
                self.posture_panel.show(a, scenario)
            if result.with_population:
                self.population_panel.show(a.population)
        self.server.flush()
        if not result.request.live:  # new meshes: their part lists and faces shown
            self.workstation_panel.refresh()
        for problem in problems:
            self.notify(None, "Workstation mesh", problem)
        with self._results:
            self.latest = result
            if result.with_population:
                self.latest_full = result
            self.results_published += 1
            self._results.notify_all()
        for listener in list(self._result_listeners):
            listener(result)
        if result.with_population:  # after latest_full is set (see ComparePanel.offer)
            self.compare_panel.offer(result)

    def stop(self) -> None:
        """Stop the assessment runner and the what-if and optimisation runs; write any pending autosave."""
        self.whatif_panel.stop()
        self.optimise_panel.stop()
        self.ctx.callbacks.drain()  # the edits already sent land before the flush
        self.runner.stop()
        self.store.flush()


def _initial_study(scenario_path: Path | None) -> LoadedScenario:
    path = scenario_path if scenario_path is not None else DEFAULT_SCENARIO
    return load_scenario(path)


def start_app(
    scenario_path: Path | None,
    studies_dir: Path,
    host: str = "127.0.0.1",
    port: int = 8080,
    *,
    allowed_origins: Collection[str] = (),
) -> tuple[viser.ViserServer, DesignerApp]:
    """Start the designer and return the server and the app (tests use the app).

    See :func:`run_server` for the arguments.

    Raises:
        ScenarioError: The starting scenario cannot be read (the autosave is only resumed
            when it is valid; a broken one is renamed aside and reported).
    """
    limit_blas_threads(1)
    compile_kernels()  # loads the cached machine code; compiles once after an install
    initial = _initial_study(scenario_path)
    store = StudyStore(studies_dir)
    notes: list[str] = []
    try:  # a user strength table beside the starting study goes with it into the folder
        copied = store.adopt_strength_table(initial)
    except StudyFileError as exc:
        copied = f"The autosave will not reopen with its strength table: {exc}"
    if copied is not None:
        notes.append(copied)
    resumed, message = store.resume_study(initial)
    if message is not None:
        notes.append(message)
    warn_if_exposed(host)
    server = viser.ViserServer(host=host, port=port, verbose=False)
    try:
        check_viser_internals(server)  # the server's parts; its GUI inputs come below
        remove_share_tunnel(server)
        install_origin_check(server, host, allowed_origins)
        app = DesignerApp(
            server,
            resumed.scenario,
            store,
            initial.scenario,
            strength_tables=resumed.strength_tables,
            initial_strength_tables=initial.strength_tables,
        )
        check_viser_internals(server)  # and its GUI inputs, before the guards reach into viser
    except BaseException:
        server.stop()
        raise
    guard_gui_updates(server, app.ctx.pending)
    limit_uploads(
        server,
        [
            (app.study_panel.upload_mesh, MAX_UPLOAD_BYTES),
            (app.study_panel.upload_study, MAX_SCENARIO_BYTES),
            (app.motion_panel.upload, MAX_MOTION_BYTES),
        ],
        lambda client_id, text: app.notify(
            server.get_clients().get(client_id), "Upload refused", text
        ),
    )
    server.stop_app = app.stop  # type: ignore[attr-defined]  # convenience for callers
    if notes:
        text = "  \n".join(notes)
        print(text)
        app.study_panel.status.content = text
    return server, app


def run_server(
    scenario_path: Path | None,
    studies_dir: Path,
    host: str = "127.0.0.1",
    port: int = 8080,
    *,
    allowed_origins: Collection[str] = (),
) -> viser.ViserServer:
    """Start the workstation designer (non-blocking) and return the started viser server.

    Args:
        scenario_path: Starting study (default ``assets/scenarios/drilling.json``); an
            autosave in ``studies_dir`` takes precedence when it is valid.
        studies_dir: Folder for the autosave, saved studies and imported meshes.
        host: Interface to bind; anything but loopback prints a warning.
        port: Port (viser takes the next free one if busy: read ``server.get_port()``).
        allowed_origins: Extra page origins allowed to open the websocket, e.g. an
            authenticating reverse proxy's ``https://designer.example:8443``; pages served by
            this server itself (same host and port, an IP or ``localhost``) are always allowed.

    Raises:
        ScenarioError: The starting scenario cannot be read.
    """
    server, _app = start_app(
        scenario_path, studies_dir, host, port, allowed_origins=allowed_origins
    )
    return server


__all__ = ["DEFAULT_SCENARIO", "DesignerApp", "ScenarioError", "run_server", "start_app"]
