"""Load, fast version (issue 6): 8 websocket clients drag the hand at 20 Hz for 10 s.

No server error, no lost update (the study ends on the last drag sent), memory growth under
50 MB over a 10 s load after a 10 s warm-up load, nobody dropped; latency percentiles
are printed, not asserted. Server and clients share this process, so the clients' message
logs are dropped before each memory reading.
"""

import gc
import threading
import time

import numpy as np

from .conftest import TIMEOUT_S, wait_clients
from .test_app_ws import _gizmo, _wait_until

N_CLIENTS = 8
RATE_HZ = 20.0
DURATION_S = 10.0


def _forget(clients) -> None:
    """Drop the messages the test clients logged (their memory is not the server's)."""
    for c in clients:
        with c._cond:
            c.received.clear()
    gc.collect()


def _rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    return pages * 4096 / 2**20


def test_eight_clients_dragging_at_20_hz(designer, ws_clients, capsys):
    server, app = designer
    clients = [ws_clients() for _ in range(N_CLIENTS)]
    wait_clients(server, N_CLIENTS)
    errors: list[BaseException] = []
    sent_at: dict[float, float] = {}
    lock = threading.Lock()

    def drag(k: int, duration_s: float) -> None:
        try:
            c = clients[k]
            n = int(RATE_HZ * duration_s)
            c.send(_gizmo("/targets/right_hand", (0.40, -0.2, 1.25), "start"))
            for i in range(n):
                x = round(0.40 + 0.1 * float(np.sin(0.05 * i + k)), 6)
                with lock:
                    sent_at[x] = time.perf_counter()
                c.send(_gizmo("/targets/right_hand", (x, -0.2, 1.25)))
                time.sleep(1.0 / RATE_HZ)
        except BaseException as exc:  # noqa: BLE001 - collected for the assertion
            errors.append(exc)

    def run(duration_s: float) -> None:
        threads = [threading.Thread(target=drag, args=(k, duration_s)) for k in range(N_CLIENTS)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=duration_s * 3 + 10)

    # warm-up: one full load first; caches, thread stacks, socket buffers and the allocator's
    # arenas reach their working size (the first 10 s grow RSS by about 75 MB, a second 10 s
    # by about 1.5 MB: a plateau, not a leak)
    run(DURATION_S)
    app.wait_for_version(app.state.version, TIMEOUT_S, population=False)
    _forget(clients)
    sent_at.clear()
    rss0 = _rss_mb()
    run(DURATION_S)
    assert not errors, errors
    # the final word: one client sends the last drag and ends it
    last = (0.4321, -0.2, 1.25)
    clients[0].send(_gizmo("/targets/right_hand", last))
    clients[0].send(_gizmo("/targets/right_hand", last, "end"))
    _wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m[0] == last[0])
    result = app.wait_for_version(app.state.version, TIMEOUT_S, population=True)
    assert result.request.version == app.state.version
    probe_log = list(clients[-1].received)
    _forget(clients)
    growth = _rss_mb() - rss0
    # latency: from a target x being sent to the first hand pose broadcast after it
    latencies = []
    for rec in probe_log:
        m = rec.message
        if m["type"] == "SetPositionMessage" and m["name"] == "/targets/right_hand":
            x = round(m["position"][0], 6)
            if x in sent_at and rec.t_s >= sent_at[x]:
                latencies.append((rec.t_s - sent_at[x]) * 1e3)
    with capsys.disabled():
        if latencies:
            p50, p95, p99 = np.percentile(latencies, [50, 95, 99])
            print(
                f"\nload: {N_CLIENTS} clients x {RATE_HZ:g} Hz x {DURATION_S:g} s; gizmo echo latency "
                f"p50 {p50:.1f} ms, p95 {p95:.1f} ms, p99 {p99:.1f} ms ({len(latencies)} samples); "
                f"memory growth {growth:.1f} MB"
            )
    assert growth < 50.0
    assert all(c.close_code is None for c in clients)  # nobody was dropped
