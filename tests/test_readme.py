"""The README's Python snippets run as written."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from robotlib.config import load_robot_config
from robotlib.runner import Runner

ROOT = Path(__file__).resolve().parent.parent
SNIPPETS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_the_opmode_in_the_readme_drives_forward():
    namespace: dict = {}
    exec(compile(SNIPPETS[0], "README.md", "exec"), namespace)
    config = load_robot_config(ROOT / "examples" / "mecanum.yaml")
    result = Runner(namespace["DriveForward"](), config, time_limit=3.0,
                    telemetry_stream=None).run()
    assert result.ok, result.summary()
    assert 0.8 < result.final_true_pose.x < 1.1  # 0.5 m/s for 2 s, from rest


def test_the_simulator_snippet_runs(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    monkeypatch.syspath_prepend(str(ROOT / "examples"))
    exec(compile(SNIPPETS[1], "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "DriveSquare ended (finished)" in out
    sys.modules.pop("drive_square", None)
