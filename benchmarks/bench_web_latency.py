"""Web latency: a gizmo update message in, the resulting scene and GUI messages out.

A real designer server runs in this process on an ephemeral port; raw websocket clients
(:mod:`app.web.wsclient`, no browser) connect to it. Client 0 drags the right-hand target the
way a browser does (one ``TransformControlsUpdateMessage`` at a time, paced like the 20 Hz
browser throttle). For each update we time, from the send, until

- ``sender``: client 0 has received both the moved hand (``SetPositionMessage`` of
  ``/human/r_hand``) and the rewritten results table (``GuiUpdateMessage``);
- ``all``: every connected client has received them (the slowest client).

The path measured: websocket -> viser -> gizmo callback -> validated edit -> latest-wins
pipeline worker (``assess`` without the population: IK, torques, 3 fatigue joints) -> one
atomic scene + GUI update -> flush -> websocket. Aim: p95 < 30 ms (1 client), < 60 ms (8).

Run: ``.venv/bin/python benchmarks/bench_web_latency.py [--samples N]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from app.web import start_app
from app.web.wsclient import WsClient
from benchmarks._stats import machine_line, summary

GIZMO = "/targets/right_hand"
PACE_S = 0.05
"""Pause between updates: the browser sends gizmo updates at most every 50 ms."""


def _update(x: float) -> dict:
    return {
        "type": "TransformControlsUpdateMessage",
        "name": GIZMO,
        "wxyz": (1.0, 0.0, 0.0, 0.0),
        "position": (x, -0.2, 1.25),
        "owner": "",
    }


def _arrival(client: WsClient, start: int, table_uuid: str, timeout_s: float) -> float:
    hand = client.wait_for(
        lambda m: m["type"] == "SetPositionMessage" and m["name"] == "/human/r_hand",
        timeout_s,
        start=start,
    )
    table = client.wait_for(
        lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == table_uuid, timeout_s, start
    )
    return max(hand.t_s, table.t_s)


def run(n_clients: int, samples: int, warmup: int) -> tuple[np.ndarray, np.ndarray]:
    """Latencies (s) at the sender and at the slowest client."""
    with tempfile.TemporaryDirectory() as studies:
        server, app = start_app(None, Path(studies), port=0)
        clients: list[WsClient] = []
        try:
            app.wait_for_version(0, 30.0, population=True)
            clients = [WsClient(server.get_port()) for _ in range(n_clients)]
            deadline = time.monotonic() + 10.0
            while len(server.get_clients()) < n_clients and time.monotonic() < deadline:
                time.sleep(0.01)
            time.sleep(0.5)  # replay done
            sender = clients[0]
            table_uuid = app.results_panel.table._impl.uuid
            sender.send({"type": "TransformControlsDragStartMessage", "name": GIZMO, "owner": ""})
            time.sleep(0.2)
            at_sender, at_all = [], []
            for i in range(warmup + samples):
                x = 0.38 + 0.12 * (0.5 + 0.5 * np.sin(i * 0.7))  # always a new target
                starts = [c.count() for c in clients]
                t0 = time.perf_counter()
                sender.send(_update(float(x)))
                arrivals = [
                    _arrival(c, s, table_uuid, 10.0) for c, s in zip(clients, starts, strict=True)
                ]
                if i >= warmup:
                    at_sender.append(arrivals[0] - t0)
                    at_all.append(max(arrivals) - t0)
                time.sleep(PACE_S)
            sender.send({"type": "TransformControlsDragEndMessage", "name": GIZMO, "owner": ""})
        finally:
            for c in clients:
                c.close()
            app.stop()
            server.stop()
    return np.array(at_sender), np.array(at_all)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--samples", type=int, default=150)
    parser.add_argument("--warmup", type=int, default=30)
    args = parser.parse_args()
    print(machine_line())
    for n, aim_ms in ((1, 30.0), (8, 60.0)):
        sender, slowest = run(n, args.samples, args.warmup)
        p95 = float(np.percentile(slowest, 95)) * 1e3
        verdict = "meets" if p95 < aim_ms else "MISSES"
        print(f"{n} client(s): sender {summary(sender)}; all clients {summary(slowest)}")
        print(f"    aim p95 < {aim_ms:.0f} ms (all clients): {verdict} ({p95:.1f} ms)")


if __name__ == "__main__":
    main()
