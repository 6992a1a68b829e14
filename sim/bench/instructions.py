"""Instructions per control loop, counted by callgrind: ``python -m sim.bench --instructions``.

Wall-clock figures move by 2x between machines; instruction counts barely move. For each plant
the benchmark's run (``sim.bench.loop.weaving_runner``) goes under ``valgrind --tool=callgrind``
for a short and a long time (5 s and 15 s by default), after a warm-up run; the difference of
their counts over the difference of their loops is the cost of one loop, with start-up, imports
and each run's set-up cancelled out. It is split into:

- ``plant``: the simulator's side of the loop, ``backend.read()`` (the plant integrated, the
  disturbances, every sensor's reading) and ``backend.write()`` (the commands latched);
- ``control``: the robot program's side, the subsystems' ``periodic()`` and the opmode's loop
  (scheduler, commands, odometry, drivebase, down to the motors' setters);
- ``runner``: the rest of robotlib's loop (pacing, the clock, the log row and telemetry).

How. Callgrind counts C functions, not Python ones. Each run is one callgrind dump: the child
calls ``math.cbrt`` (libm's ``cbrt``, which nothing else here calls) before and after it, and
callgrind dumps its counts on every entry to ``cbrt`` (``--dump-before``). A part is counted in
runs of its own in which it, and only it, is called through C (ctypes calls libc's ``bsearch``
over one element, whose comparison calls the part back once): its figure is the inclusive count
of libffi's ``ffi_call`` there, less the cost of that round trip itself, measured by calls of an
empty function. The total comes from runs without call-backs, so it is exact; the runner's part
is what the total leaves. The child runs with string hashing seeded and numpy's BLAS on one
thread, whose idle spinning callgrind would count otherwise.
"""

from __future__ import annotations

import argparse
import ctypes
import ctypes.util
import gc
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

#: The default short and long runs (simulated s), as in issue 16's figure.
SHORT_S, LONG_S = 5.0, 15.0

#: Why there is no count, when valgrind is missing.
NO_VALGRIND = (
    "instruction counts skipped: valgrind is not installed "
    "(Debian/Ubuntu: apt-get install valgrind; Fedora: dnf install valgrind)"
)

#: The libm function whose every entry ends a callgrind dump: the runs' bounds.
MARKER = "cbrt"
#: libffi's entry point, through which every ctypes call goes.
FFI_CALL = "ffi_call"
#: Empty calls through C that measure the cost of the round trip.
CALIBRATION_CALLS = 300

#: What a run measures: the loop's total, or the part called through C.
TOTAL, PLANT, CONTROL = "total", "plant", "control"

_COMPARE = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)


class InstructionCountError(RuntimeError):
    """Callgrind did not run, or its counts cannot be attributed to the runs."""


# -- the child, under callgrind ---------------------------------------------------------------
class _CallThrough:
    """Calls no-argument Python functions through libc's ``bsearch`` over one element, which
    calls its comparison (the function) exactly once; ``calls`` counts them."""

    def __init__(self) -> None:
        self.calls = 0
        self._item = ctypes.c_long(0)  # the one element, also the key
        bsearch = ctypes.CDLL(ctypes.util.find_library("c")).bsearch
        bsearch.restype = ctypes.c_void_p
        bsearch.argtypes = [
            ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t, _COMPARE
        ]  # fmt: skip
        item, size = ctypes.byref(self._item), ctypes.sizeof(self._item)
        self._search: Callable[[object], object] = lambda compare: bsearch(
            item, item, 1, size, compare
        )

    def wrap(self, function: Callable[[], object]) -> Callable[[], None]:
        """``function`` called through C; what it raises is raised again on the Python side."""
        raised: list[BaseException] = []

        def compare(_key: object, _item: object) -> int:
            try:
                function()
            except BaseException as error:  # ctypes would print and drop it
                raised.append(error)
            return 0

        c_compare = _COMPARE(compare)
        search = self._search

        def wrapped() -> None:
            self.calls += 1
            search(c_compare)
            if raised:
                raise raised.pop()

        wrapped.c_compare = c_compare  # type: ignore[attr-defined]  # kept alive with it
        return wrapped


def _nothing() -> None:
    """The empty function of the calibration."""


def _child(robot: Path, plants: Sequence[str], durations: Sequence[float], period: float) -> int:
    """Run the measured runs under callgrind, each between two marker calls; print one JSON
    line per run, in order."""
    from robotlib.command import CommandScheduler
    from robotlib.config import load_robot_config
    from sim.bench.loop import weaving_runner

    through = _CallThrough()
    config = load_robot_config(robot)

    def measured(what: dict, function: Callable[[], object]) -> None:
        calls = through.calls
        gc.collect()
        math.cbrt(1.0)
        function()
        math.cbrt(1.0)
        what["calls"] = through.calls - calls
        print(json.dumps(what), flush=True)

    def calibrate() -> None:
        empty = through.wrap(_nothing)
        for _ in range(CALIBRATION_CALLS):
            empty()

    def plant_through_c(backend) -> None:  # noqa: ANN001 (a Backend)
        backend.read = through.wrap(backend.read)
        backend.write = through.wrap(backend.write)

    def control_through_c(_backend) -> None:  # noqa: ANN001 (a Backend)
        scheduler = CommandScheduler.get_instance()
        scheduler.run_subsystems = through.wrap(scheduler.run_subsystems)

    measured({"kind": "calibration"}, calibrate)
    for plant in plants:
        weaving_runner(config, plant, duration=min(durations), period=period).run()  # warm-up
        for kind, setup in ((TOTAL, None), (PLANT, plant_through_c), (CONTROL, control_through_c)):
            for duration in durations:
                runner = weaving_runner(
                    config, plant, duration=duration, period=period, setup=setup
                )
                if kind == CONTROL:
                    runner.opmode.run_loop = through.wrap(runner.opmode.run_loop)
                what: dict = {"kind": kind, "plant": plant}

                def run(runner=runner, what=what) -> None:  # noqa: ANN001
                    result = runner.run()
                    if not result.ok:
                        raise InstructionCountError(f"{what['plant']}: {result.summary()}")
                    what["loops"] = result.loops

                measured(what, run)
    return 0


# -- the parent: run the child, read the dumps ------------------------------------------------
class _Dump:
    """One callgrind dump: its place, what triggered it, its total count, and the number of
    calls into libffi's ``ffi_call`` with their inclusive count."""

    def __init__(self, path: Path) -> None:
        self.part = 0
        self.trigger = ""
        self.total = 0
        self.ffi_calls = self.ffi_cost = 0
        callee = ""
        counting = False
        with open(path, encoding="utf-8", errors="replace") as lines:
            for line in lines:
                if counting:  # the cost line after ``calls=``: position, then the count
                    fields = line.split()
                    self.ffi_cost += int(fields[1]) if len(fields) > 1 else 0
                    counting = False
                elif line.startswith("cfn="):
                    callee = line[4:].strip()
                elif line.startswith("calls="):
                    if callee == FFI_CALL:
                        self.ffi_calls += int(line[6:].split()[0])
                        counting = True
                elif line.startswith("part:"):
                    self.part = int(line[5:])
                elif line.startswith("desc: Trigger:"):
                    self.trigger = line[len("desc: Trigger:") :].strip()
                elif line.startswith("totals:"):
                    self.total = int(line[7:])


def _measured_dumps(directory: Path, runs: int) -> list[_Dump]:
    """The dumps of the ``runs`` measured runs, in order: every second marker dump."""
    dumps = sorted((_Dump(path) for path in directory.glob("callgrind.out*")), key=lambda d: d.part)
    marked = [d for d in dumps if d.trigger == f"--dump-before={MARKER}"]
    if len(marked) != 2 * runs:
        raise InstructionCountError(
            f"{len(marked)} dumps at {MARKER}() for {runs} runs (2 each): "
            f"something else in the process calls {MARKER}()"
        )
    return marked[1::2]


def _valgrind_version(valgrind: str) -> str:
    done = subprocess.run([valgrind, "--version"], capture_output=True, text=True, check=False)
    return done.stdout.strip() or "valgrind"


def measure(
    robot: Path,
    plants: Sequence[str],
    *,
    short: float = SHORT_S,
    long: float = LONG_S,
    period: float = 0.01,
) -> dict:
    """Instructions per loop of each plant's benchmark run, split as in the module docstring;
    ``{"skipped": reason}`` without valgrind.

    :raises InstructionCountError: valgrind failed, or the counts do not match the runs.
    """
    if not 0.0 < short < long:
        raise InstructionCountError(f"need 0 < short < long run, got {short} and {long} s")
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        return {"skipped": NO_VALGRIND}
    with tempfile.TemporaryDirectory(prefix="robotlib-callgrind-") as folder:
        directory = Path(folder)
        command = [
            valgrind,
            "--tool=callgrind",
            f"--callgrind-out-file={directory / 'callgrind.out'}",
            f"--dump-before={MARKER}",
            "--compress-strings=no",
            "--compress-pos=no",
            sys.executable,
            "-m",
            "sim.bench.instructions",
            "--robot",
            str(robot),
            "--period",
            repr(period),
            "--durations",
            repr(short),
            repr(long),
            *[arg for plant in plants for arg in ("--plant", plant)],
        ]
        # one BLAS thread: numpy's OpenBLAS pool spins after a call, and callgrind counts the
        # spinning of every thread (it swings the figure by about 10k a loop from run to run)
        env = dict(os.environ, PYTHONHASHSEED="0", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
        done = subprocess.run(command, capture_output=True, text=True, env=env, check=False)
        if done.returncode != 0:
            tail = "\n".join(done.stderr.strip().splitlines()[-15:])
            raise InstructionCountError(f"the callgrind run failed ({done.returncode}):\n{tail}")
        runs = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
        dumps = _measured_dumps(directory, len(runs))
    return {
        "counter": _valgrind_version(valgrind) + " --tool=callgrind",
        "runs_s": [short, long],
        "loop_period_s": period,
        "plants": _per_loop(runs, dumps),
    }


def _per_loop(runs: list[dict], dumps: list[_Dump]) -> dict:
    """Each plant's instructions per loop, in total and in parts, from the runs' dumps."""
    for run, dump in zip(runs, dumps, strict=True):
        if dump.ffi_calls != run["calls"]:
            raise InstructionCountError(
                f"{dump.ffi_calls} calls of {FFI_CALL}() counted in a run that made "
                f"{run['calls']}: is {FFI_CALL} libffi's entry point here?"
            )
    round_trip = dumps[0].ffi_cost / dumps[0].ffi_calls
    counts: dict[tuple[str, str], list[tuple[int, float]]] = {}
    for run, dump in zip(runs[1:], dumps[1:], strict=True):
        if run["kind"] == TOTAL:
            count = float(dump.total)
        else:
            count = dump.ffi_cost - dump.ffi_calls * round_trip
        counts.setdefault((run["plant"], run["kind"]), []).append((run["loops"], count))
    figures = {}
    for plant in dict.fromkeys(run["plant"] for run in runs[1:]):
        per_loop = {}
        for kind in (TOTAL, PLANT, CONTROL):
            (loops_short, short), (loops_long, long) = counts[plant, kind]
            per_loop[kind] = (long - short) / (loops_long - loops_short)
        total, plant_part, control = per_loop[TOTAL], per_loop[PLANT], per_loop[CONTROL]
        figures[plant] = {
            "per_loop": round(total),
            "plant": round(plant_part),
            "control": round(control),
            "runner": round(total - plant_part - control),
            "loops": loops_long - loops_short,
        }
    return figures


def main(argv: Sequence[str] | None = None) -> int:
    """The child's entry point, which ``measure`` runs under callgrind."""
    parser = argparse.ArgumentParser(prog="python -m sim.bench.instructions")
    parser.add_argument("--robot", type=Path, required=True)
    parser.add_argument("--plant", action="append", required=True)
    parser.add_argument("--durations", type=float, nargs=2, required=True)
    parser.add_argument("--period", type=float, required=True)
    args = parser.parse_args(argv)
    return _child(args.robot, args.plant, args.durations, args.period)


if __name__ == "__main__":
    sys.exit(main())
