"""Results of a run against its truth: a figure like the paper's Fig. 7 and a table.

``python -m wind_vector_estimator.cli.report RUN_DIR`` reads ``airflow.csv`` and
``wind.csv`` (the estimates, written by wind_stack --output) and ``motor_log.csv``
(the simulator's log with the truth), and writes ``fig7.png`` and ``results.md``.

The run is split at every change of the true airflow (speed or angle). For each
segment with airflow and longer than ``settle_after``, from ``settle_after`` seconds
after its start to its end:

* steady-state error: mean estimate minus truth (V in %, alpha in deg);
* MAPE: mean absolute percentage error of V and of alpha;
* worst sample: largest absolute error of a single estimate;
* settling time: time after the change until the estimate's running mean over
  ``window`` s enters the band (2 % of V, 0.5 deg of alpha) and stays in it to the end
  of the segment.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.io.tables import read_table

SPEED_BAND = 0.02                  # relative
ANGLE_BAND = math.radians(0.5)     # [rad]


@dataclass(frozen=True)
class SegmentResult:
    start: float
    end: float
    true_speed: float
    true_angle: float
    speed_error_percent: float     # steady-state (mean) error
    angle_error_deg: float
    speed_mape: float
    angle_mape: float
    speed_worst_percent: float
    angle_worst_deg: float
    speed_settling: float          # [s], inf if never settled
    angle_settling: float


def running_mean(x: np.ndarray, n: int) -> np.ndarray:
    """Mean of the last n samples (fewer at the start)."""
    c = np.cumsum(np.insert(x, 0, 0.0))
    k = np.arange(1, len(x) + 1)
    lo = np.maximum(k - n, 0)
    return (c[k] - c[lo]) / (k - lo)


def settling_time(t: np.ndarray, err: np.ndarray, band: float, start: float) -> float:
    outside = np.flatnonzero(np.abs(err) > band)
    if len(outside) == 0:
        return 0.0
    if outside[-1] == len(err) - 1:
        return math.inf
    return float(t[outside[-1] + 1] - start)


def segments(t, true_speed, true_angle):
    change = np.flatnonzero((np.diff(true_speed) != 0) | (np.diff(true_angle) != 0)) + 1
    edges = [0, *change.tolist(), len(t)]
    return [(edges[i], edges[i + 1]) for i in range(len(edges) - 1)]


def evaluate(wind: dict[str, np.ndarray], settle_after: float = 1.0,
             window: float = 0.2) -> list[SegmentResult]:
    t = wind["time"]
    V, A = wind["wind_speed"], wind["airflow_angle"]
    TV, TA = wind["true_wind_speed"], wind["true_airflow_angle"]
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1e-3
    n = max(1, int(round(window / dt)))
    results = []
    for a, b in segments(t, TV, TA):
        if TV[a] <= 0.0 or b - a < 2:
            continue
        tt = t[a:b]
        steady = tt >= tt[0] + settle_after
        if not steady.any():  # shorter than the settling allowance: no steady state
            continue
        ev = (V[a:b] - TV[a:b]) / TV[a:b]
        ea = A[a:b] - TA[a:b]
        mv, ma = running_mean(V[a:b], n), running_mean(A[a:b], n)
        rel_angle = np.abs(ea[steady]) / max(abs(TA[a]), 1e-12)
        results.append(SegmentResult(
            float(tt[0]), float(tt[-1]), float(TV[a]), float(TA[a]),
            100 * float(np.mean(ev[steady])), math.degrees(float(np.mean(ea[steady]))),
            100 * float(np.mean(np.abs(ev[steady]))),
            100 * float(np.mean(rel_angle)) if TA[a] != 0 else math.nan,
            100 * float(np.max(np.abs(ev[steady]))), math.degrees(float(np.max(np.abs(
                ea[steady])))),
            settling_time(tt, (mv - TV[a:b]) / TV[a:b], SPEED_BAND, float(tt[0])),
            settling_time(tt, ma - TA[a:b], ANGLE_BAND, float(tt[0]))))
    return results


def table(results: list[SegmentResult]) -> str:
    lines = [
        "| segment [s] | truth V [m/s], alpha [deg] | V error (mean) [%] | alpha error (mean) "
        "[deg] | MAPE V [%] | MAPE alpha [%] | worst sample V [%] / alpha [deg] | "
        "settling V / alpha [s] |",
        "|---|---|---|---|---|---|---|---|"]
    for r in results:
        lines.append(
            f"| {r.start:.3f}-{r.end:.3f} | {r.true_speed:.2f}, {math.degrees(r.true_angle):.1f} "
            f"| {r.speed_error_percent:+.2f} | {r.angle_error_deg:+.3f} | {r.speed_mape:.2f} "
            f"| {r.angle_mape:.2f} | {r.speed_worst_percent:.2f} / {r.angle_worst_deg:.3f} "
            f"| {r.speed_settling:.3f} / {r.angle_settling:.3f} |")
    return "\n".join(lines)


def figure(airflow: dict[str, np.ndarray], wind: dict[str, np.ndarray], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    ta, tw = airflow["time"], wind["time"]
    panels = [
        (ta, airflow.get("inflow_velocity_1"), airflow.get("true_inflow_velocity_1"),
         "$V_{p1}$ [m/s]"),
        (ta, airflow.get("inflow_velocity_2"), airflow.get("true_inflow_velocity_2"),
         "$V_{p2}$ [m/s]"),
        (tw, wind["wind_speed"], wind["true_wind_speed"], "$V$ [m/s]"),
        (tw, np.degrees(wind["airflow_angle"]), np.degrees(wind["true_airflow_angle"]),
         r"$\alpha$ [deg]"),
    ]
    for ax, (t, est, truth, label) in zip(axes, panels, strict=True):
        if est is not None:
            ax.plot(t, est, lw=0.8, label="estimate")
        if truth is not None:
            ax.plot(t, truth, "k--", lw=1.0, label="truth")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    no_flow = wind["status"] == 1
    if no_flow.any():
        axes[3].fill_between(tw, *axes[3].get_ylim(), where=no_flow, color="0.9",
                             label="no airflow (alpha undefined)")
    axes[0].legend(loc="lower right")
    axes[3].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Wind vector estimation from counter-torque (cf. the paper's Fig. 7)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def join_truth(estimates: dict[str, np.ndarray], log: dict[str, np.ndarray]) -> None:
    """Add the log's true_* columns to ``estimates`` at equal times (NaN where absent)."""
    index = {t: k for k, t in enumerate(log["time"].tolist())}
    rows = np.array([index.get(t, -1) for t in estimates["time"].tolist()])
    for name, col in log.items():
        if name.startswith("true_"):
            estimates[name] = np.where(rows >= 0, col[np.maximum(rows, 0)], np.nan)


def write_report(run_dir: Path, title: str = "windvec run") -> tuple[Path, Path, list]:
    wind = read_table(run_dir / "wind.csv")
    log = read_table(run_dir / "motor_log.csv")
    airflow = read_table(run_dir / "airflow.csv") if (run_dir / "airflow.csv").exists() \
        else {"time": log["time"]}
    join_truth(airflow, log)
    join_truth(wind, log)
    results = evaluate(wind)
    fig_path = run_dir / "fig7.png"
    figure(airflow, wind, fig_path)
    md = run_dir / "results.md"
    counts = np.bincount(wind["status"].astype(int), minlength=len(WindStatus))
    names = [s.name for s in sorted(WindStatus)]
    md.write_text(
        f"# {title}\n\nSteady state from 1 s after each change to the next; settling: "
        "the 0.2 s running mean enters and stays within 2 % of V / 0.5 deg of alpha.\n\n"
        f"{table(results)}\n\nWind estimates: {len(wind['time'])}; by status: "
        + ", ".join(f"{n} {c}" for n, c in zip(names, counts, strict=False)) + "\n")
    return fig_path, md, results


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m wind_vector_estimator.cli.report RUN_DIR", file=sys.stderr)
        return 2
    fig, md, _ = write_report(Path(args[0]))
    print(md.read_text())
    print(f"figure: {fig}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
