"""Field plots write a PNG."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

from robotlib.geometry import Pose2d
from sim.plot import plot_run, robot_outline


def test_plot_run_writes_a_png(tmp_path):
    true = [
        Pose2d(0.6 * math.sin(t), 0.6 - 0.6 * math.cos(t), t) for t in [k * 0.05 for k in range(80)]
    ]
    estimate = [(p.x * 1.02, p.y, p.heading) for p in true]
    path = [(0.6 * math.sin(p), 0.6 - 0.6 * math.cos(p)) for p in [k * 0.26 for k in range(19)]]
    out = plot_run(
        path,
        true,
        estimate,
        tmp_path / "runs" / "arc.png",
        robot_length=0.43,
        robot_width=0.4,
        title="C2 arc",
    )
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG") and len(data) > 10_000
    assert plot_run(None, true, [], tmp_path / "b.png", robot_length=0.4, robot_width=0.4).exists()


def test_robot_outline_is_rotated_with_the_heading():
    corners, tick = robot_outline(Pose2d(1.0, 2.0, math.pi / 2), 0.4, 0.2)
    assert len(corners) == 5 and corners[0] == corners[-1]
    front_left = corners[0]  # (+l/2, +w/2) in the robot frame: ahead and to the left
    assert front_left[0] < 1.0 and front_left[1] > 2.0
    assert tick[1][0] == 1.0 + 0.2 * math.cos(math.pi / 2) and abs(tick[1][1] - 2.2) < 1e-12


def test_import_sim_does_not_import_matplotlib():
    code = "import sim, sim.backend, sys; print('matplotlib' in sys.modules)"
    root = Path(__file__).resolve().parent.parent
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root
    )
    assert result.stdout.strip() == "False"
