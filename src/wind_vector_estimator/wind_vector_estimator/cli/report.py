"""Results of a run against its truth: a figure like the paper's Fig. 7 and a table.

``python -m wind_vector_estimator.cli.report RUN_DIR`` reads ``airflow.csv`` and
``wind.csv`` (the estimates, written by wind_stack --output) and ``motor_log.csv``
(the simulator's log with the truth), and writes ``fig7.png`` and ``results.md``;
for a run with the 3D truth (``true_velocity_*`` in the log) and the vector estimate
(``velocity_*`` in wind.csv) also ``wind3d.png``: the estimated vs true air velocity
components, azimuth and elevation over time with the 2-sigma band of the reported
variances (where recorded), the status, and which fused rotors were used
(``rotors_used``), and a table of the vector's accuracy in results.md.

The run is split at every change of the true airflow (speed or angle). For each
segment with airflow and longer than ``settle_after``, from ``settle_after`` seconds
after its start to its end:

* steady-state error: mean estimate minus truth (V in %, alpha in deg);
* MAPE: mean absolute percentage error of V and of alpha;
* worst sample: largest absolute error of a single estimate;
* settling time: time after the change until the estimate's running mean over
  ``window`` s enters the band (2 % of V, 0.5 deg of alpha) and stays in it to the end
  of the segment.

The vector table (:func:`evaluate_vector`) takes the segments of constant true air
velocity longer than ``settle_after`` (2 s), or, when the truth keeps changing (a
rotation, gusts), everything from ``settle_after`` after the airflow starts, and gives
the share of each status, the error |v_hat - v| / |v| (mean and worst), the reported
2-sigma of the vector (the longest semi-axis of the reported 2-sigma ellipsoid among
the observed principal axes, median; an axis with the unobserved variance 1e6, e.g.
the normal of two rotors' plane, is not observed) and the share of samples whose error
lies within the reported 2-sigma along each observed principal axis (coverage).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, WindStatus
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
            100 * float(np.mean(rel_angle)) if abs(TA[a]) > 1e-9 else math.nan,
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


@dataclass(frozen=True)
class VectorResult:
    start: float
    end: float
    steady: bool                   # constant truth (else: a rotation or gusts)
    true_speed: float              # mean |v| [m/s]
    true_azimuth: float            # at the start [rad]
    true_elevation: float          # [rad]
    status_shares: dict            # WindStatus name -> share of samples
    error_mean_percent: float      # |v_hat - v| / |v|
    error_worst_percent: float
    reported_two_sigma: float      # median longest observed semi-axis of the 2-sigma
                                   # ellipsoid [m/s]
    coverage: float                # share within 2 sigma on every observed principal axis
                                   # (nan: no covariance recorded)
    observed_axes: int             # principal axes with less than the unobserved variance
                                   # (most samples)


VELOCITY = ("velocity_x", "velocity_y", "velocity_z")
TRUE_VELOCITY = ("true_velocity_x", "true_velocity_y", "true_velocity_z")
#: A principal axis of the reported covariance is observed below this variance.
OBSERVED_LIMIT = 0.1 * UNOBSERVED_VARIANCE
COVARIANCE = ("velocity_covariance_xx", "velocity_covariance_xy", "velocity_covariance_xz",
              "velocity_covariance_yy", "velocity_covariance_yz", "velocity_covariance_zz")


def has_vector_truth(wind: dict[str, np.ndarray]) -> bool:
    """Does ``wind`` (joined with its truth) hold the vector estimate and its 3D truth?"""
    return all(k in wind for k in VELOCITY + TRUE_VELOCITY) and \
        bool(np.isfinite(wind["true_velocity_x"]).any())


def covariance_matrices(wind: dict[str, np.ndarray]) -> np.ndarray | None:
    """The reported 3x3 velocity covariances, (n, 3, 3), or None if not recorded."""
    if not all(k in wind for k in COVARIANCE):
        return None
    xx, xy, xz, yy, yz, zz = (np.asarray(wind[k], dtype=float) for k in COVARIANCE)
    return np.stack([np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1),
                     np.stack([xz, yz, zz], -1)], -2)


def vector_windows(t, truth: np.ndarray, settle_after: float) -> list[tuple[int, int, bool]]:
    """(start, end, steady) index windows: constant-truth segments from ``settle_after``
    after their start, or the whole airflow from ``settle_after`` after it begins."""
    speed = np.linalg.norm(truth, axis=1)
    change = np.flatnonzero(np.any(np.diff(truth, axis=0) != 0, axis=1)) + 1
    edges = [0, *change.tolist(), len(t)]
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if speed[a] > 0 and t[b - 1] - t[a] > settle_after:
            out.append((int(np.searchsorted(t, t[a] + settle_after)), b, True))
    flowing = np.flatnonzero(speed > 0)
    if not out and len(flowing):
        a = int(np.searchsorted(t, t[flowing[0]] + settle_after))
        if a < len(t):
            out.append((a, len(t), False))
    return out


def evaluate_vector(wind: dict[str, np.ndarray], settle_after: float = 2.0
                    ) -> list[VectorResult]:
    """The vector estimate's accuracy against its 3D truth (see the module docstring)."""
    t = wind["time"]
    est = np.column_stack([wind[k] for k in VELOCITY])
    truth = np.column_stack([wind[k] for k in TRUE_VELOCITY])
    C = covariance_matrices(wind)
    status = wind["status"].astype(int)
    results = []
    for a, b, steady in vector_windows(t, truth, settle_after):
        e, v = est[a:b] - truth[a:b], truth[a:b]
        speed = np.linalg.norm(v, axis=1)
        rel = np.linalg.norm(e, axis=1) / np.where(speed > 0, speed, np.inf)
        shares = {s.name: float(np.mean(status[a:b] == s)) for s in WindStatus
                  if np.any(status[a:b] == s)}
        two_sigma, coverage, observed = math.nan, math.nan, 0
        if C is not None:
            lam, U = np.linalg.eigh(C[a:b])
            lam = np.maximum(lam, 1e-300)
            seen = lam < OBSERVED_LIMIT
            observed = int(np.bincount(seen.sum(axis=1), minlength=4).argmax())
            two_sigma = float(np.median(2.0 * np.sqrt(np.max(np.where(seen, lam, 0.0),
                                                             axis=1))))
            z = np.abs(np.einsum("nji,nj->ni", U, e)) / np.sqrt(lam)
            coverage = float(np.mean(np.all((z <= 2.0) | ~seen, axis=1)))
        results.append(VectorResult(
            float(t[a]), float(t[b - 1]), steady, float(np.mean(speed)),
            float(wind.get("true_azimuth", np.zeros(len(t)))[a]),
            float(wind.get("true_elevation", np.zeros(len(t)))[a]), shares,
            100 * float(np.mean(rel)), 100 * float(np.max(rel)), two_sigma, coverage,
            observed))
    return results


def vector_table(results: list[VectorResult]) -> str:
    lines = [
        "| window [s] | truth |v| [m/s], azimuth, elevation [deg] | status shares | "
        "error |v_hat - v| / |v| mean / worst [%] | reported 2-sigma [m/s] (observed axes) | "
        "within 2-sigma [%] |",
        "|---|---|---|---|---|---|"]
    for r in results:
        truth = (f"{r.true_speed:.2f}, {math.degrees(r.true_azimuth):.1f}, "
                 f"{math.degrees(r.true_elevation):.1f}" if r.steady else
                 f"{r.true_speed:.2f} (mean; varying)")
        shares = ", ".join(f"{k} {100 * v:.1f} %" for k, v in r.status_shares.items())
        lines.append(f"| {r.start:.3f}-{r.end:.3f} | {truth} | {shares} | "
                     f"{r.error_mean_percent:.2f} / {r.error_worst_percent:.2f} | "
                     f"{r.reported_two_sigma:.3g} ({r.observed_axes}) | "
                     f"{100 * r.coverage:.1f} |")
    return "\n".join(lines)


def _wrapped_like(estimate: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(estimate, truth) of an angle, the truth unwrapped and the estimate within pi of it."""
    unwrapped = np.unwrap(truth)
    return unwrapped + np.angle(np.exp(1j * (estimate - truth))), unwrapped


def figure_3d(wind: dict[str, np.ndarray], path: Path, rotors: int | None = None) -> None:
    """Estimated vs true air velocity and direction with 2-sigma bands, status, and the
    fused rotors used over time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = wind["time"]
    fig, axes = plt.subplots(7, 1, figsize=(9, 14), sharex=True,
                             gridspec_kw={"height_ratios": [2, 2, 2, 2, 2, 0.6, 1.6]})
    C = covariance_matrices(wind)
    panels = [(wind[e], wind[k], None if C is None else C[:, i, i], f"$v_{'xyz'[i]}$ [m/s]")
              for i, (e, k) in enumerate(zip(VELOCITY, TRUE_VELOCITY, strict=True))]
    for name, label in (("azimuth", "azimuth [deg]"), ("elevation", "elevation [deg]")):
        est, truth = wind[name], wind.get(f"true_{name}", np.full(len(t), np.nan))
        if name == "azimuth":
            est, truth = _wrapped_like(est, truth)
        var = wind.get(f"{name}_variance")
        panels.append((np.degrees(est), np.degrees(truth),
                       None if var is None else np.degrees(np.sqrt(var)) ** 2, label))
    for ax, (est, truth, var, label) in zip(axes, panels, strict=False):
        ax.plot(t, est, lw=0.8, label="estimate")
        ax.plot(t, truth, "k--", lw=1.0, label="truth")
        lo, hi = np.nanmin(np.concatenate([est, truth])), np.nanmax(np.concatenate([est,
                                                                                    truth]))
        pad = max(0.1 * (hi - lo), 0.5)
        if var is not None:
            sd = np.sqrt(np.maximum(var, 0.0))
            ax.fill_between(t, est - 2 * sd, est + 2 * sd, color="C0", alpha=0.25, lw=0,
                            label="2-sigma (reported)")
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="lower right", fontsize=8)
    status = wind["status"].astype(int)
    codes = sorted(WindStatus)
    axes[5].imshow(status[None, :], aspect="auto", interpolation="nearest",
                   extent=(t[0], t[-1], 0, 1), cmap="tab10", vmin=0, vmax=9)
    present = [s for s in codes if np.any(status == s)]
    axes[5].set_yticks([])
    axes[5].set_ylabel("status", rotation=0, ha="right")
    cmap = matplotlib.colormaps["tab10"]
    axes[5].legend(handles=[matplotlib.patches.Patch(color=cmap(int(s) / 9), label=s.name)
                            for s in present], loc="upper left", ncol=len(present),
                   fontsize=7, bbox_to_anchor=(0, 1.9))
    used = wind.get("rotors_used")
    if used is not None:
        used = used.astype(np.int64)
        n = rotors or max(int(used.max()).bit_length(), 1)
        bits = (used[None, :] >> np.arange(n)[:, None]) & 1
        axes[6].imshow(bits, aspect="auto", interpolation="nearest", cmap="Greys",
                       extent=(t[0], t[-1], n + 0.5, 0.5), vmin=0, vmax=1)
        axes[6].set_yticks(range(1, n + 1))
        axes[6].set_ylabel("fused rotor\nused (black)")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Air velocity relative to the body (body frame): estimate vs truth")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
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
    text = (f"# {title}\n\nSteady state from 1 s after each change to the next; settling: "
            "the 0.2 s running mean enters and stays within 2 % of V / 0.5 deg of alpha.\n\n"
            f"{table(results)}\n\nWind estimates: {len(wind['time'])}; by status: "
            + ", ".join(f"{n} {c}" for n, c in zip(names, counts, strict=False)) + "\n")
    if has_vector_truth(wind) and len(wind["time"]):
        rotors = sum(1 for k in log if k.startswith("current_"))
        figure_3d(wind, run_dir / "wind3d.png", rotors)
        text += ("\n## Air velocity vector (wind3d.png)\n\nFrom 2 s after each change of "
                 "the true air velocity (or after the airflow starts, when it keeps "
                 "changing).\n\n" + vector_table(evaluate_vector(wind)) + "\n")
    md.write_text(text)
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
