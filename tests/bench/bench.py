"""The benchmark of issue 4: the ``step`` scenario (paper preset, 50 s, h = 1 ms) with

(a) the orchestrator CLI (``orchestrator scenario step ... --quiet``, wall time of the process),
(b) the FMPy master of ``tests/closed_loop/fmpy_master.py`` (Gauss-Seidel, results in memory),
(c) ecos (``ecospy``, N native steps in one call, with its own CSV writer),
(d) the monolithic Rust loop that calls the model code without FMI
    (``target/release/monolithic-step`` or ``target/release/examples/monolithic``),

all measured in one run, best of ``--repeat`` (3). Prints the wall times and the ratios of each
to the orchestrator, next to the issue's goals. No assertions: this is a measurement.

Run with ``cargo xtask bench`` (packages the FMUs first), or directly with the test venv:
``tests/.venv/bin/python tests/bench/bench.py``. Every contender loads the FMUs from scratch
(extraction and instantiation are inside the timed region, as in the orchestrator's process
time); the orchestrator and ecos write a result CSV, the FMPy master keeps its results in memory.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS))

from closed_loop import runs  # noqa: E402

REPO = runs.REPO
FMU_DIR = REPO / "target" / "fmu"
MONOLITHIC = (REPO / "target" / "release" / "monolithic-step",
              REPO / "target" / "release" / "examples" / "monolithic")
GOALS = {
    "FMPy master": "orchestrator >= 100x faster",
    "ecos": "orchestrator at least as fast (>= 1x)",
    "monolithic Rust loop": "orchestrator within 1.3x (ratio >= 0.77)",
}


def best_of(repeat: int, run) -> float:
    """The smallest wall time of ``repeat`` calls of ``run()``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def run_process(command: list[str]) -> None:
    done = subprocess.run(command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} exited with {done.returncode}: {done.stderr}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per contender (best is kept)")
    args = parser.parse_args()

    ce150, fisc = FMU_DIR / "CE150.fmu", FMU_DIR / "FISC.fmu"
    for fmu in (ce150, fisc):
        if not fmu.exists():
            print(f"{fmu} is missing: run `cargo xtask fmus` first", file=sys.stderr)
            return 1

    results: dict[str, float | None] = {}
    notes: dict[str, str] = {}
    scratch = Path(tempfile.mkdtemp(prefix="ce150-bench-"))

    # (a) the orchestrator
    name = "orchestrator"
    if runs.ORCHESTRATOR.exists():
        command = runs.orchestrator_command(scratch / "orchestrator.csv", "step", "paper")
        try:
            results[name] = best_of(args.repeat, lambda: run_process(command))
            notes[name] = " ".join(Path(c).name if i == 0 else c for i, c in enumerate(command))
        except RuntimeError as error:
            results[name], notes[name] = None, f"failed: {error}"
    else:
        results[name], notes[name] = None, f"not built ({runs.ORCHESTRATOR} is missing)"

    # (b) the FMPy master
    from closed_loop import fmpy_master

    name = "FMPy master"
    results[name] = best_of(args.repeat, lambda: fmpy_master.run_closed_loop(
        str(ce150), str(fisc), scenario="step", preset="paper", h=runs.H,
        stop_time=runs.STOP_TIME))
    notes[name] = "Python, FMU2Slave, Gauss-Seidel, 6 FMI calls per step"

    # (c) ecos
    name = "ecos"
    try:
        from closed_loop import ecos_master

        csv_path = scratch / "ecos.csv"
        results[name] = best_of(args.repeat, lambda: ecos_master.run_step_with_csv(
            str(ce150), str(fisc), csv_path, preset="paper", h=runs.H, stop_time=runs.STOP_TIME))
        notes[name] = "ecospy, fixed-step Jacobi (TBB parallel), N native steps in one call + CSV writer"
    except (ImportError, OSError, RuntimeError) as error:
        results[name], notes[name] = None, f"failed: {error}"

    # (d) the monolithic Rust loop
    name = "monolithic Rust loop"
    binary = next((path for path in MONOLITHIC if path.exists()), None)
    if binary is None:
        results[name] = None
        notes[name] = "skipped: none of " + ", ".join(str(p.relative_to(REPO)) for p in MONOLITHIC)
    else:
        try:
            results[name] = best_of(args.repeat, lambda: run_process([str(binary)]))
            notes[name] = f"{binary.relative_to(REPO)} (process wall time)"
        except RuntimeError as error:
            results[name], notes[name] = None, f"failed: {error}"

    print_table(results, notes, args.repeat)
    for path in scratch.iterdir():
        path.unlink()
    os.rmdir(scratch)
    return 0


def print_table(results: dict[str, float | None], notes: dict[str, str], repeat: int) -> None:
    orchestrator = results.get("orchestrator")
    print(f"step scenario, paper preset, 0..{runs.STOP_TIME:g} s, h = {runs.H:g} s "
          f"({round(runs.STOP_TIME / runs.H)} steps), best of {repeat}")
    print()
    header = f"{'contender':<22} {'wall time [s]':>14} {'its time / orchestrator':>24}  goal"
    print(header)
    print("-" * len(header))
    for name, seconds in results.items():
        wall = "-" if seconds is None else f"{seconds:.4f}"
        if seconds is None or orchestrator is None or name == "orchestrator":
            ratio = "-"
        else:
            ratio = f"{seconds / orchestrator:.2f}x"
        print(f"{name:<22} {wall:>14} {ratio:>24}  {GOALS.get(name, '')}")
    print()
    for name, note in notes.items():
        print(f"  {name}: {note}")


if __name__ == "__main__":
    sys.exit(main())
