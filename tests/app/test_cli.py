import json
import subprocess
import sys

from app.cli import main


def test_cases_text_and_json(capsys):
    assert main(["cases", "table1"]) == 0
    out = capsys.readouterr().out
    assert "Table 1" in out and "S+2σ" in out
    assert main(["cases", "all", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"table1", "table2"} <= set(doc)


def test_console_script_invalid_worker_exits_2_without_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "app.cli", "serve", "--stature-m", "5", "--port", "0"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 2
    assert "stature_m must be a number from 1.2 to 2.3" in proc.stderr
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
