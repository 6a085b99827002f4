"""wind_calibrate's report (report.md) and figures (C_Q against J, residuals)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: Elasticity below which the inversion is ill-conditioned: a C_Q error costs more than
#: twice as much airspeed error (relative).
ILL_CONDITIONED = 0.5
#: Most samples drawn per figure.
FIGURE_SAMPLES = 20000


def _ms(x: float) -> str:
    return f"{x:+.2f}"


def write_report(path: Path, cal) -> None:
    fit, s = cal.fit, cal.settings
    lo, hi = fit.advance_ratio_range
    t_lo, t_hi = fit.table_range(s["extrapolation"])
    used = [g for g in cal.segments if g.used]
    out = [f"# Calibration of {cal.rotor}", "",
           f"Input: `{cal.input}`. Table: `{cal.table_path}`.", "",
           "## Selection", "",
           f"{len(cal.segments)} steady segments (speed steps: the 2 Hz low-passed speed "
           f"changing faster than {s['step_rate']:g} rad/s^2; each segment from "
           f"{s['settle_time']:g} s after a step, at least {s['min_duration']:g} s). Used "
           f"when: speed span <= {100 * s['max_speed_span']:g} % (`steady`), mean shaft "
           f"power >= {s['min_shaft_power']:g} W (`power`), mean speed <= "
           f"{s['max_speed']:g} rad/s = {s['max_speed'] * 30 / math.pi:.0f} rpm (`speed`), "
           f"label >= 0 and J <= {s['max_advance_ratio']:g} (`label`). {len(used)} used, "
           f"{sum(g.samples for g in used)} samples.", "",
           "| time [s] | label V_p [m/s] | rpm | J | shaft power [W] | speed span [%] | "
           "samples | used |", "|---|---|---|---|---|---|---|---|"]
    for g in cal.segments:
        out.append(f"| {g.time[0]:.2f}-{g.time[1]:.2f} | {g.airspeed:.2f} | "
                   f"{g.angular_velocity * 30 / math.pi:.0f} | {g.advance_ratio:.3f} | "
                   f"{g.shaft_power:.1f} | {100 * g.speed_span:.2f} | {g.samples} | "
                   f"{'yes' if g.used else 'no: ' + ', '.join(g.rejected)} |")
    choice, rms = cal.rpm_choice
    rpm_text = (f"held-out airspeed RMS without / with it {rms['none']:.3f} / "
                f"{rms['linear']:.3f} m/s (leaving out one airspeed at a time)" if rms else
                "not checked (needs three or more airspeeds)" if s["rpm_dependence"] == "auto"
                else f"set by rpm_dependence = {s['rpm_dependence']}")
    coef = ", ".join(f"{x:.5g}" for x in fit.coefficients)
    out += ["", "## Fit", "",
            f"ln C_Q = polyval([{coef}], J)"
            + (f" + {fit.rpm_coefficient * 1000:.4f} (rpm - {fit.reference_rpm:.0f}) / 1000"
               if fit.rpm_dependent else "")
            + f" (degree {fit.degree}, weighted for airspeed error). Speed term: "
            f"{'used' if choice else 'not used'}; {rpm_text}.", "",
            f"- Relative C_Q residual (weighted RMS over the samples): "
            f"{100 * fit.residual_std:.2f} %; over the operating points' means: "
            f"torque_coefficient_std = {cal.torque_coefficient_std:.3g}.",
            f"- Calibrated J range {lo:.3f}-{hi:.3f}, rpm {fit.rpm_range[0]:.0f}-"
            f"{fit.rpm_range[1]:.0f}. The table spans J {t_lo:.3f}-{t_hi:.3f}: beyond the data "
            "it is an extrapolation (ln C_Q linear); beyond the table the estimator clamps J "
            "(OUT_OF_RANGE)."]
    grid = np.linspace(lo, hi, 9)
    E = fit.elasticity(grid)
    out += ["", "Conditioning: E = -d ln C_Q / d ln J (a 1 % C_Q error is a 1/E % airspeed "
            f"error); below {ILL_CONDITIONED} the inversion is ill-conditioned.", "",
            "| J | " + " | ".join(f"{j:.3f}" for j in grid) + " |",
            "|---|" + "---|" * len(grid),
            "| C_Q | " + " | ".join(f"{c:.5f}" for c in fit.torque_coefficient(grid)) + " |",
            "| E | " + " | ".join(f"{e:.2f}" for e in E) + " |"]
    weak = grid[E < ILL_CONDITIONED]
    if len(weak):
        out += ["", f"Ill-conditioned (E < {ILL_CONDITIONED}) for J <= {weak.max():.3f}: "
                "airspeed errors there are large for small C_Q errors."]
    out += ["", "## Residuals per operating point", "",
            "V_p estimated: the written table inverted at the operating point's mean C_Q "
            "and speed (what the estimator does, without its noise).", "",
            "| label V_p [m/s] | rpm | J | samples | C_Q | fitted | residual [%] | "
            "V_p estimated [m/s] | error [m/s] | E | in fit |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in cal.points:
        out.append(f"| {p.inflow_velocity:.2f} | {p.rpm:.0f} | {p.advance_ratio:.3f} | "
                   f"{p.segment.samples} | {p.torque_coefficient:.5f} | {p.fitted:.5f} | "
                   f"{100 * (p.torque_coefficient / p.fitted - 1):+.2f} | "
                   f"{p.estimated_inflow:.2f} | {_ms(p.estimated_inflow - p.inflow_velocity)} | "
                   f"{p.elasticity:.2f} | {'yes' if p.axial else 'no'} |")
    errors = np.array([p.estimated_inflow - p.inflow_velocity for p in cal.points if p.axial])
    out += ["", f"RMS over the fitted operating points: {math.sqrt(np.mean(errors ** 2)):.3f} "
            "m/s (in-sample)."]
    out += ["", "## Inertia", ""]
    inertia = cal.inertia
    if inertia is None:
        out.append("Not estimated (fit_inertia false): the rotor's inertia "
                   f"{cal.inertia_used:.4g} kg m^2 is kept.")
    else:
        if inertia.inertia is None:
            out.append(f"{len(inertia.steps)} usable spin-up steps (3 needed, median > 0): "
                       f"not estimated; the rotor's inertia {cal.inertia_used:.4g} kg m^2 is "
                       "kept.")
        else:
            out.append(f"J_w = {inertia.inertia:.4g} kg m^2 (median of {len(inertia.steps)} "
                       f"spin-up steps; spread 1.48 MAD {inertia.spread:.2g}), by a "
                       "torque-balance regression around each step with the drive torque "
                       "and a local load line.")
        if inertia.steps:
            out += ["", "| time [s] | rpm before -> after | J_w [kg m^2] |", "|---|---|---|"]
            out += [f"| {x.time:.2f} | {x.speed_before * 30 / math.pi:.0f} -> "
                    f"{x.speed_after * 30 / math.pi:.0f} | {x.inertia:.4g} |"
                    for x in inertia.steps]
    if cal.sensitivity is not None:
        out += ["", "## Angular sensitivity (eq. 18)", "",
                f"V_p / V = cos(w a + psi): w = {cal.sensitivity[0]:.4f}, psi = "
                f"{cal.sensitivity[1]:.4f} rad, from the operating points at every angle."]
    out += ["", "## Files", "", "- `torque_coefficient.csv`: the table; `calibrated.yaml`: the "
            "params overlay; `torque_coefficient.png`, `residuals.png`: the figures."]
    path.write_text("\n".join(out) + "\n")


def write_figures(directory: Path, cal) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fit, s = cal.fit, cal.samples
    n = len(s["advance_ratio"])
    pick = np.linspace(0, n - 1, min(n, FIGURE_SAMPLES)).astype(int) if n else np.zeros(0, int)
    labels = np.round(s["airspeed"], 2)
    speeds = np.unique(labels)
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, max(len(speeds), 1)))
    fig, ax = plt.subplots(figsize=(8, 5))
    for v, col in zip(speeds, colours, strict=False):
        k = pick[labels[pick] == v]
        ax.plot(s["advance_ratio"][k], s["torque_coefficient"][k], ".", ms=1.5, color=col,
                alpha=0.3)
        pts = [p for p in cal.points if p.axial and round(p.segment.airspeed, 2) == v]
        ax.plot([p.advance_ratio for p in pts], [p.torque_coefficient for p in pts], "o",
                color=col, mec="k", label=f"{v:g} m/s (segment means)")
    lo, hi = fit.advance_ratio_range
    t_lo, t_hi = fit.table_range(cal.settings["extrapolation"])
    rpms = [None] if not fit.rpm_dependent else list(fit.rpm_range)
    for r in rpms:
        tag = "" if r is None else f", {r:.0f} rpm"
        J = np.linspace(lo, hi, 200)
        ax.plot(J, fit.torque_coefficient(J, r), "k-", lw=1.2, label="fit" + tag)
        for a, b in ((t_lo, lo), (hi, t_hi)):
            J = np.linspace(a, b, 20)
            ax.plot(J, fit.torque_coefficient(J, r), "k--", lw=1.0)
    ax.set_xlabel("advance ratio J [-]")
    ax.set_ylabel("torque coefficient C_Q [-]")
    ax.set_title(f"{cal.rotor}: C_Q from the observer's Q_hat (dashed: extrapolation)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(directory / "torque_coefficient.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for v, col in zip(speeds, colours, strict=False):
        pts = [p for p in cal.points if round(p.segment.airspeed, 2) == v]
        axes[0].plot([p.advance_ratio for p in pts],
                     [100 * (p.torque_coefficient / p.fitted - 1) for p in pts], "o", color=col,
                     mec="k", label=f"{v:g} m/s")
        axes[1].plot([p.rpm for p in pts], [p.estimated_inflow - p.inflow_velocity
                                            for p in pts], "o", color=col, mec="k")
    axes[0].set_xlabel("J [-]")
    axes[0].set_ylabel("C_Q residual [%]")
    axes[1].set_xlabel("rpm")
    axes[1].set_ylabel("V_p error at the segment mean [m/s]")
    for a in axes:
        a.axhline(0.0, color="k", lw=0.8)
        a.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(directory / "residuals.png", dpi=110)
    plt.close(fig)
