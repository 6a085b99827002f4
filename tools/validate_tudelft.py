#!/usr/bin/env python3
"""Cross-validation of wind_calibrate + wind_replay on the TU Delft wind-tunnel log.

    source setup.sh && python tools/validate_tudelft.py [--data LOG.csv.gz] [--out DIR]

For each fold, the calibration sees only part of the log (the other rows' airspeed
label is blanked, so wind_calibrate cannot select them), and the estimator then runs
causally over the whole log at its 500 Hz; the error is evaluated on the held-out
part, on the samples the authors evaluate (their selection: shaft power 0.874 U I >
20 W, |d rpm/dt| < 500 rpm/s, rpm < 10 000, J > 0.2, on their 5 Hz zero-phase
filtered signals). Folds: IN (calibrate on everything: the authors' setting), LOSO
(leave one tunnel speed out: calibrate on two, estimate the third) and STEP (calibrate
on the odd rpm steps, estimate the even ones, and the reverse). The authors' model 1,
V = b1 omega + b2 P^2 / omega^5, is refitted on the same folds (with their non-causal
inputs) for comparison. Prints Markdown tables (docs/validation.md) and writes the
figure of the estimate against the truth over time to DIR (default docs/figures).
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np
from scipy.signal import butter, filtfilt

from wind_vector_estimator.cli.calibrate import calibrate
from wind_vector_estimator.cli.replay import replay
from wind_vector_estimator.core.calibration.segments import speed_steps
from wind_vector_estimator.io.motor_log import read_motor_log
from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.testing.shared import shared_data

ROOT = Path(__file__).resolve().parents[1]
DATA = shared_data(ROOT, "tudelft", "wind_tunnel.csv.gz")
RIG = ROOT / "config" / "tudelft.yaml"
D, FS = 0.2032, 500.0
ETA_AUTHORS = 0.874
PUBLISHED = (2.63e-2, -7.82e11)   # the authors' model 1 coefficients
#: Tunnel speeds [m/s] and the time their first rpm step starts [s] (README of the data).
BLOCKS = {9.93: 694.0, 15.0: 874.5, 18.02: 1109.5}


def lowpass(x, fc=5.0):
    b, a = butter(2, fc / (FS / 2))
    return filtfilt(b, a, x)


class Log:
    def __init__(self, path: Path):
        c, _ = read_motor_log(path, 1, False, [1], need_extra=["airspeed"])
        self.columns = c
        self.t, self.I, self.U, self.w, self.V = (c["time"], c["current_1"], c["voltage_1"],
                                                  c["omega_1"], c["airspeed"])
        self.w_f = lowpass(self.w)
        self.P_f = lowpass(self.U * self.I)
        rpm_f = self.w_f * 30 / math.pi
        drpm = np.gradient(rpm_f, 1 / FS)
        with np.errstate(divide="ignore", invalid="ignore"):
            J = self.V / (self.w_f / (2 * math.pi) * D)
        self.selection = ((ETA_AUTHORS * self.P_f > 20.0) & (np.abs(drpm) < 500.0)
                          & (rpm_f < 10000.0) & (J > 0.2) & np.isfinite(J))
        # rpm step k of a block: after the middle of its k-th speed step
        in_step = speed_steps(self.w, 1 / FS, 150.0).astype(int)
        up, down = np.flatnonzero(np.diff(in_step) == 1), np.flatnonzero(np.diff(in_step) == -1)
        starts = self.t[(up + down[np.searchsorted(down, up)]) // 2]
        self.block = np.full(len(self.t), np.nan)
        self.step = np.zeros(len(self.t), int)
        for v, t0 in BLOCKS.items():
            m = np.isclose(self.V, v, atol=1e-6)
            self.block[m] = v
            first = starts[starts >= t0 - 1.0]
            self.step[m] = np.searchsorted(first, self.t[m], side="right")

    def write_fold(self, path: Path, keep: np.ndarray) -> None:
        label = np.where(keep, self.V, np.nan)
        cols = [self.t, self.I, self.U, self.w, label]
        with path.open("w") as f:
            f.write("time,current_1,voltage_1,omega_1,airspeed\n")
            np.savetxt(f, np.column_stack(cols), fmt=["%.6f", "%.4f", "%.4f", "%.5f", "%.4f"],
                       delimiter=",")


def run_fold(log: Log, keep: np.ndarray, work: Path, name: str, extra: list[str],
             keep_dir: Path | None) -> np.ndarray:
    fold = work / f"{name}.csv"
    log.write_fold(fold, keep)
    cal_dir = (keep_dir or work) / name
    calibrate([str(RIG), *extra], str(fold), str(cal_dir))
    out = work / f"{name}_est.csv"
    replay([str(RIG), *extra, str(cal_dir / "calibrated.yaml")], str(DATA), str(out))
    return read_table(out)["inflow_velocity_1"]


def authors_fit(log: Log, train: np.ndarray) -> np.ndarray:
    w, P = log.w_f, ETA_AUTHORS * log.P_f
    X = np.column_stack([w, P ** 2 / np.maximum(w, 1.0) ** 5])
    scale = np.abs(X[train]).max(axis=0)  # the columns differ by 1e13
    b = np.linalg.lstsq(X[train] / scale, log.V[train], rcond=None)[0]
    return X / scale @ b


def stats(e: np.ndarray) -> str:
    return f"{math.sqrt(np.mean(e ** 2)):.2f} ({np.mean(e):+.2f})" if len(e) else "-"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", default=str(DATA))
    parser.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    parser.add_argument("--extra", action="append", default=[], help="params overlay for "
                        "calibration and estimation (a variant)")
    parser.add_argument("--keep", help="keep each fold's calibration directory here")
    parser.add_argument("--no-figure", action="store_true")
    args = parser.parse_args()
    log = Log(Path(args.data))
    sel, blk, step = log.selection, log.block, log.step
    speeds = sorted(BLOCKS)
    folds = {"IN": [(np.ones(len(sel), bool), np.ones(len(sel), bool))]}
    folds["LOSO"] = [(~np.isclose(blk, v), np.isclose(blk, v)) for v in speeds]
    odd = step % 2 == 1
    folds["STEP"] = [(odd, ~odd), (~odd, odd)]
    ours: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    theirs: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for kind, pairs in folds.items():
            ours[kind], theirs[kind] = [], []
            for k, (train, test) in enumerate(pairs):
                V_hat = run_fold(log, train, work, f"{kind}{k}", args.extra,
                                 Path(args.keep) if args.keep else None)
                ours[kind].append((V_hat, test))
                theirs[kind].append((authors_fit(log, sel & train), test))
        published = PUBLISHED[0] * log.w_f + PUBLISHED[1] * (ETA_AUTHORS * log.P_f) ** 2 \
            / np.maximum(log.w_f, 1.0) ** 5
        print("## Overall (RMSE (bias) [m/s] on the authors' selection of the held-out part)\n")
        print("| fold | ours | authors' model 1 refitted |\n|---|---|---|")
        for kind in folds:
            for k, ((Vo, test), (Va, _)) in enumerate(zip(ours[kind], theirs[kind],
                                                          strict=True)):
                m = sel & test
                print(f"| {kind} {k} | {stats((Vo - log.V)[m])} | {stats((Va - log.V)[m])} |")
            if len(ours[kind]) > 1:
                ro = [math.sqrt(np.mean((Vo - log.V)[sel & te] ** 2)) for Vo, te in ours[kind]]
                ra = [math.sqrt(np.mean((Va - log.V)[sel & te] ** 2)) for Va, te in theirs[kind]]
                print(f"| {kind} average | {np.mean(ro):.2f} | {np.mean(ra):.2f} |")
        print(f"| published coefficients, IN | | {stats((published - log.V)[sel])} |")
        print("\n## Per operating point (RMSE (bias) [m/s])\n")
        print("| V [m/s] | step | rpm | J | samples | authors IN (published) | ours IN | "
              "ours LOSO | ours STEP |\n|---|---|---|---|---|---|---|---|---|")
        for v in speeds:
            for s in sorted(set(step[sel & np.isclose(blk, v)])):
                m = sel & np.isclose(blk, v) & (step == s)
                rpm = float(np.mean(log.w_f[m])) * 30 / math.pi
                J = v / (rpm / 60 * D)
                cells = [stats((published - log.V)[m])]
                for kind in ("IN", "LOSO", "STEP"):
                    Vo = next(Vo for Vo, te in ours[kind] if te[m].all())
                    cells.append(stats((Vo - log.V)[m]))
                print(f"| {v:g} | {s} | {rpm:.0f} | {J:.3f} | {int(m.sum())} | "
                      + " | ".join(cells) + " |")
        if not args.no_figure:
            Path(args.out).mkdir(parents=True, exist_ok=True)
            figure(log, ours, published, Path(args.out) / "tudelft_estimate_vs_time.png")


def figure(log: Log, ours, published, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    V_in = ours["IN"][0][0]
    V_lo = np.full(len(log.t), np.nan)
    for Vo, te in ours["LOSO"]:
        V_lo[te] = Vo[te]
    fig, axes = plt.subplots(3, 1, figsize=(11, 9))
    for ax, v in zip(axes, sorted(BLOCKS), strict=True):
        t0 = BLOCKS[v] + 20.0
        m = (log.t >= t0) & (log.t < t0 + 60.0)
        t = log.t[m]
        ax.plot(t, V_in[m], lw=0.6, color="C0", label="ours, calibrated on all (IN)")
        ax.plot(t, V_lo[m], lw=0.6, color="C3", label="ours, this speed left out (LOSO)")
        ax.plot(t, published[m], lw=0.8, color="C2", label="authors' model 1 (published, "
                "non-causal)")
        ax.plot(t, log.V[m], "k", lw=1.2, label="tunnel airspeed")
        s = m & log.selection
        ax.plot(log.t[s], np.full(s.sum(), v - 4.0), "|", ms=3, color="0.5",
                label="evaluated samples")
        ax.set_ylim(v - 5.0, v + 5.0)
        ax.set_ylabel("V_p [m/s]")
        ax.grid(True, alpha=0.3)
        ax.set_title(f"{v:g} m/s: rpm steps every 10 s (causal estimate at 500 Hz)", fontsize=9)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print(f"\nfigure: {path}")


if __name__ == "__main__":
    main()
