import json
import re
import signal
import subprocess
import sys
import urllib.request

from app.cli import main


def test_cases_text_and_json(capsys):
    assert main(["cases", "table1"]) == 0
    out = capsys.readouterr().out
    assert "Table 1" in out and "S+2σ" in out
    assert main(["cases", "all", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"table1", "table2"} <= set(doc)


def test_serve_with_an_invalid_scenario_exits_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "worker": {"stature_m": 5}}')
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "app.cli",
            "serve",
            "--scenario",
            str(bad),
            "--studies",
            str(tmp_path / "s"),
            "--port",
            "0",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 2
    assert "worker.stature_m" in proc.stderr and "less than or equal to 2.3" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_unknown_subcommand_is_a_usage_error():
    proc = subprocess.run(
        [sys.executable, "-m", "app.cli", "cases", "table9"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 2 and "invalid choice" in proc.stderr


def test_serve_starts_the_designer_on_loopback(tmp_path):
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "app.cli",
            "serve",
            "--studies",
            str(tmp_path / "studies"),
            "--port",
            "0",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = ""
        for _ in range(200):
            line = proc.stdout.readline()
            if "Workstation Designer at" in line or proc.poll() is not None:
                break
        match = re.search(r"http://127\.0\.0\.1:(\d+)", line)
        assert match, line
        with urllib.request.urlopen(f"http://127.0.0.1:{match.group(1)}/", timeout=30) as resp:
            assert resp.status == 200
        assert (tmp_path / "studies").is_dir()
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
