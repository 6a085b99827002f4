"""wind_observability: which air directions a vehicle's rotors observe, and how well.

    wind_observability --params-file VEHICLE.yaml [--params-file MORE.yaml]
                       [--speeds 3,5,8,10] [--rpm 1500,2500,3500] [--output-dir DIR]
    wind_observability --params-file VEHICLE.yaml --point V,AZ_DEG,EL_DEG[,RPM[,RPM..]]
    wind_observability --params-file VEHICLE.yaml --at TIME

The prediction is the steady state of the estimator the params files describe
(:mod:`wind_vector_estimator.core.fusion.observability`): each fused rotor's inflow
model on the noise-free torque of its propeller, and the vector fusion's covariance for
constant inputs (``fusion.method`` is taken as ``vector``). The params files are read as
wind_replay reads them (later files override).

* **Map** (default): over ``--directions`` nearly uniform directions on the sphere and
  ``--horizontal`` directions at elevation 0, for each wind speed of ``--speeds`` [m/s]
  and each rotor-speed setting of ``--rpm`` [rpm] (a common speed, or one speed per
  fused rotor joined by ``/``, e.g. ``3200/3200/1500/1500/3200/3200``): the share of
  directions fully observed (status OK), partial (PARTIAL) and with no usable rotor, and
  the median and 90th percentile 2-sigma of the air velocity in its worst observed
  direction. Markdown to stdout; with ``--output-dir`` also ``DIR/observability.md`` and
  the azimuth-elevation maps ``DIR/status.png`` and ``DIR/two_sigma.png`` (one panel
  per speed and rotor-speed setting).
* **One operating point** (``--point``; ``--at TIME``: the wind and speed commands of
  the params files' ``/**/propeller_sim`` block at TIME [s], its plant's C_Q and eq. 18
  sensitivity): per rotor V_p, J, status and sigma of V_p; the fused status, estimate,
  covariance and 2-sigma. Azimuth and elevation [deg] of the direction the air comes
  from, body frame (azimuth about z from x, elevation towards z).

Bad arguments or parameters: a message and exit code 2.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wind_vector_estimator.config.build import (
    load_propeller_tables,
    pipeline_config,
    rig_values,
    rotor_setup,
)
from wind_vector_estimator.config.loading import check_keys, merged, read_params_files
from wind_vector_estimator.config.schema import DEFAULT_TABLE
from wind_vector_estimator.core.fusion.observability import (
    ObservabilityModel,
    Prediction,
    Summary,
    air_direction,
    azimuth_elevation,
    fibonacci_directions,
    horizontal_directions,
    summarise,
    usable_bands,
)
from wind_vector_estimator.core.status import RotorStatus, WindStatus
from wind_vector_estimator.core.validation import ConfigError

PROG = "wind_observability"
DEFAULT_RPM = "1500,2500,3500"
#: The simulator's defaults of what an operating point reads from its block
#: (propeller_sim.params.SIMULATOR), for a block that does not set them.
SIM_DEFAULTS = {
    "wind.speed.times": [0.0, 2.0], "wind.speed.values": [0.0, 5.0],
    "wind.speed.interpolation": "step",
    "wind.angle.times": [0.0, 6.0], "wind.angle.values": [math.radians(10.0),
                                                          math.radians(15.0)],
    "wind.angle.interpolation": "step",
    "wind.elevation.times": [0.0], "wind.elevation.values": [0.0],
    "wind.elevation.interpolation": "step",
    "speed_command.times": [0.0], "speed_command.values": [2500.0],
    "speed_command.interpolation": "step",
    "plant.sensitivity_gain": 1.0, "plant.sensitivity_phase": 0.0,
    "plant.torque_coefficient_table": "", "plant.torque_coefficient_smoothing": "none",
}


@dataclass(frozen=True)
class Vehicle:
    """The fused rotors of a params file and the steady-state model of their fusion."""

    name: str
    rotors: tuple[str, ...]
    model: ObservabilityModel
    blocks: list


def load_vehicle(params_files: list[str], plant: bool = False) -> Vehicle:
    """The vehicle of the params files; with ``plant`` the propellers' true C_Q and
    eq. 18 sensitivity are the ``/**/propeller_sim`` block's (as the simulator's plant
    has them), else the estimator's own (a model-matched plant)."""
    blocks = read_params_files(params_files)
    fusion_values = merged(blocks, "/fusion")
    names = rig_values(fusion_values)["rotor_names"]
    from wind_vector_estimator.ros.runtime.components import stack_nodes
    # The estimator's nodes' blocks are checked; the simulator's is the simulator's to
    # check (only the schedules read here are, by _schedule).
    check_keys(blocks, {fqn: specs for fqn, specs in stack_nodes("", names).items()
                        if not fqn.endswith("/propeller_sim")})
    config = pipeline_config({**fusion_values, "method": "vector"}).method
    setups = [rotor_setup(merged(blocks, f"/{n}/observer"), n) for n in config.names]
    maps, sensitivity = None, None
    if plant:
        sim = {**SIM_DEFAULTS, **merged(blocks, "/propeller_sim")}
        maps = []
        for name in config.names:  # as the simulator builds its plant (propeller_sim.params)
            parameter = "plant.torque_coefficient_table" if \
                sim["plant.torque_coefficient_table"] else f"{name}.torque_coefficient_table"
            table = sim["plant.torque_coefficient_table"] or merged(
                blocks, "/propeller_sim").get(parameter, DEFAULT_TABLE)
            maps.append(load_propeller_tables(table, parameter, sim[
                "plant.torque_coefficient_smoothing"]).torque_coefficient)
        sensitivity = (float(sim["plant.sensitivity_gain"]),
                       float(sim["plant.sensitivity_phase"]))
    model = ObservabilityModel(config, [s.inflow for s in setups], maps, sensitivity)
    return Vehicle(Path(params_files[0]).stem, config.names, model, blocks)


# ----------------------------------------------------------------- scenario point
def _schedule(values: dict, name: str, t: float) -> float:
    """A simulator schedule ``name`` (times, values, interpolation) at time t."""
    times = values.get(f"{name}.times")
    vals = values.get(f"{name}.values")
    interpolation = values.get(f"{name}.interpolation", "step")
    if not isinstance(times, list) or not isinstance(vals, list) or not times or \
            len(times) != len(vals):
        raise ConfigError(f"parameter '{name}': give times and values of the same length")
    if any(b <= a for a, b in zip(times, times[1:], strict=False)):
        raise ConfigError(f"parameter '{name}.times' = {times}: must be strictly increasing")
    if interpolation not in ("step", "linear"):
        raise ConfigError(f"parameter '{name}.interpolation' = {interpolation!r}: must be "
                          "one of step, linear")
    k = int(np.searchsorted(times, t, side="right")) - 1
    if k < 0:
        return float(vals[0])
    if k >= len(times) - 1 or interpolation == "step":
        return float(vals[k])
    frac = (t - times[k]) / (times[k + 1] - times[k])
    return float(vals[k] + frac * (vals[k + 1] - vals[k]))


@dataclass(frozen=True)
class OperatingPoint:
    """Wind speed [m/s], azimuth and elevation [rad] of where the air comes from (body
    frame), and each fused rotor's speed [rpm]."""

    speed: float
    azimuth: float
    elevation: float
    rpm: tuple[float, ...]


def scenario_point(vehicle: Vehicle, t: float) -> OperatingPoint:
    """The operating point of the ``/**/propeller_sim`` block at time t [s]: the wind
    speed (without gusts), azimuth and elevation schedules, and per rotor its
    ``<rotor>.speed_command`` schedule if given, else ``speed_command``."""
    sim = {**SIM_DEFAULTS, **merged(vehicle.blocks, "/propeller_sim")}
    rpm = tuple(_schedule(sim, f"{r}.speed_command" if f"{r}.speed_command.values" in sim
                          else "speed_command", t) for r in vehicle.rotors)
    return OperatingPoint(max(_schedule(sim, "wind.speed", t), 0.0),
                          _schedule(sim, "wind.angle", t), _schedule(sim, "wind.elevation", t),
                          rpm)


def scenario_prediction(params_files: list[str], t: float,
                        plant: bool = True) -> tuple[Vehicle, OperatingPoint, Prediction]:
    """The predicted steady state at a scenario's operating point at time t [s]:
    (vehicle, operating point, prediction of one row). The prediction's ``covariance``
    is what the estimator should report there once settled, ``estimate`` its noise-free
    value (biased where the plant's C_Q differs from the estimator's); compare the
    simulator's errors with it. With ``plant`` (default) the propellers are the
    simulator's plant (its C_Q table as measured, its eq. 18 sensitivity)."""
    vehicle = load_vehicle(params_files, plant=plant)
    point = scenario_point(vehicle, t)
    return vehicle, point, vehicle.model.predict(point.speed, point.azimuth,
                                                 point.elevation, np.array(point.rpm))


# --------------------------------------------------------------------------- map
@dataclass(frozen=True)
class Cell:
    """One (wind speed, rotor-speed setting) of the map."""

    speed: float
    rpm: str  # label: "2500" or "3200/1500/..."
    sphere: Summary
    horizontal: Summary


def rpm_label(rpm: np.ndarray) -> str:
    values = np.atleast_1d(rpm)
    if np.all(values == values[0]):
        return f"{values[0]:g}"
    return "/".join(f"{x:g}" for x in values)


def survey(model: ObservabilityModel, speeds, rpm_sets, sphere: int = 2000,
           horizontal: int = 360) -> list[Cell]:
    """The map's cells: for each speed and rotor-speed setting, the summaries over
    ``sphere`` Fibonacci directions and ``horizontal`` horizontal ones."""
    u_s, u_h = fibonacci_directions(sphere), horizontal_directions(horizontal)
    cells = []
    for V in speeds:
        for rpm in rpm_sets:
            cells.append(Cell(V, rpm_label(rpm),
                              summarise(model.predict_vector(V * u_s, rpm)),
                              summarise(model.predict_vector(V * u_h, rpm))))
    return cells


def _pct(x: float) -> str:
    return f"{100.0 * x:.0f}"


def _m(x: float, digits: int = 3) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{digits}f}"


def map_table(cells: list[Cell]) -> str:
    lines = ["| V [m/s] | rpm | sphere full / partial / none [%] | sphere full to 3 % "
             "[%] | horizontal full / partial / none [%] | horizontal full to 3 % [%] | "
             "2σ vector, median / 90 % (sphere, full) [m/s] | 2σ speed, median [m/s] | "
             "2σ vector, median (horizontal) [m/s] | usable rotors (mean) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cells:
        s, h = c.sphere, c.horizontal
        lines.append(f"| {c.speed:g} | {c.rpm} | {_pct(s.full)} / {_pct(s.partial)} / "
                     f"{_pct(s.none)} | {_pct(s.accurate)} | {_pct(h.full)} / "
                     f"{_pct(h.partial)} / {_pct(h.none)} | {_pct(h.accurate)} "
                     f"| {_m(s.median_two_sigma)} / {_m(s.p90_two_sigma)} | "
                     f"{_m(s.median_speed_two_sigma)} | {_m(h.median_two_sigma)} | "
                     f"{s.mean_usable:.2f} |")
    return "\n".join(lines)


def _best(cells: list[Cell], part: str) -> Cell:
    """The cell with the largest share fully observed to 3 %; ties: the larger share
    fully observed, then the smaller median 2-sigma."""
    def key(c):
        s = getattr(c, part)
        return (round(s.accurate, 6), round(s.full, 6),
                -(s.median_two_sigma if math.isfinite(s.median_two_sigma) else 1e9))
    return max(cells, key=key)


def best_table(cells: list[Cell]) -> str:
    """Per wind speed, the rotor-speed setting that observes the most directions to 3 %
    (2-sigma of the vector at most 3 % of V), over the sphere and the horizontal."""
    lines = ["| V [m/s] | best rpm (sphere) | sphere full / to 3 % [%] | 2σ vector, median "
             "[m/s] | best rpm (horizontal) | horizontal full / to 3 % [%] | 2σ vector, "
             "median (horiz.) [m/s] |", "|---|---|---|---|---|---|---|"]
    for V in dict.fromkeys(c.speed for c in cells):
        row = [c for c in cells if c.speed == V]
        bs, bh = _best(row, "sphere"), _best(row, "horizontal")
        lines.append(f"| {V:g} | {bs.rpm} | {_pct(bs.sphere.full)} / "
                     f"{_pct(bs.sphere.accurate)} | {_m(bs.sphere.median_two_sigma)} | "
                     f"{bh.rpm} | {_pct(bh.horizontal.full)} / {_pct(bh.horizontal.accurate)}"
                     f" | {_m(bh.horizontal.median_two_sigma)} |")
    return "\n".join(lines)


def rotor_table(vehicle: Vehicle) -> str:
    lines = ["| rotor | axis (x, y, z) | azimuth / elevation [deg] |", "|---|---|---|"]
    for name, a in zip(vehicle.rotors, vehicle.model.A, strict=True):
        az, el = azimuth_elevation(a)
        lines.append(f"| {name} | ({a[0]:.3f}, {a[1]:.3f}, {a[2]:.3f}) | "
                     f"{math.degrees(az):.1f} / {math.degrees(el):.1f} |")
    return "\n".join(lines)


def band_table(vehicle: Vehicle, rpms) -> str:
    """Where the first fused rotor's inflow model reports OK, per rotor speed."""
    inflow = vehicle.model.inflows[0]
    plant = vehicle.model.plant_maps[0]
    lines = [f"| rpm | J where {vehicle.rotors[0]} measures (status OK) | V_p there [m/s] |",
             "|---|---|---|"]
    for rpm in rpms:
        bands = usable_bands(inflow, rpm, plant)
        nD = rpm / 60.0 * inflow.diameter
        lines.append(f"| {rpm:g} | " + ", ".join(f"{lo:.3f}-{hi:.3f}" for lo, hi in bands)
                     + " | " + ", ".join(f"{lo * nD:.2f}-{hi * nD:.2f}" for lo, hi in bands)
                     + " |")
    return "\n".join(lines)


def report(vehicle: Vehicle, params_files, cells: list[Cell], rpm_sets, sphere: int,
           horizontal: int) -> str:
    m = vehicle.model
    c = m.config
    inflow = m.inflows[0]
    common = sorted({float(x) for s in rpm_sets for x in np.atleast_1d(s)})
    full = "3D" if m.geometry_rank == 3 else f"rank {m.geometry_rank} (the directions " \
        "their axes span; the others are never observed)"
    text = [
        f"# Observability map: {vehicle.name}",
        "",
        f"Generated by `{PROG} " + " ".join(f"--params-file {p}" for p in params_files)
        + " ...`: the steady state the estimator reports (rotor inflow models on the "
        "noise-free torque, the vector fusion's covariance for constant inputs). "
        f"{len(vehicle.rotors)} fused rotors spanning {full}; forgetting factor "
        f"{c.forgetting_factor:g}, C_Q model std {inflow.torque_coefficient_std:.3g}, "
        f"C_Q error correlation {c.model_correlation:g}. Sphere: {sphere} nearly uniform "
        f"directions; horizontal: {horizontal} at elevation 0. Full = status OK (the usable "
        "rotors' axes span what all the fused axes span), partial = PARTIAL, none = no "
        "usable rotor; to 3 %: fully observed with 2σ vector at most 3 % of V. 2σ vector = "
        "2 sqrt(largest variance of the air velocity over its observed directions), "
        "medians over the fully observed directions.",
        "", "## Rotors", "", rotor_table(vehicle),
        "", "## Where a rotor measures", "", band_table(vehicle, common),
        "", "## Map", "", map_table(cells),
        "", "## Best rotor speed per wind speed", "", best_table(cells), ""]
    return "\n".join(text)


# ------------------------------------------------------------------------ figures
def figures(vehicle: Vehicle, speeds, rpm_sets, directory: Path,
            resolution: float = 3.0) -> list[Path]:
    """Azimuth-elevation maps (one panel per speed and rotor-speed setting) of the
    status and of the vector's 2-sigma; returns the files written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm

    az = np.radians(np.arange(-180.0 + resolution / 2, 180.0, resolution))
    el = np.radians(np.arange(-90.0 + resolution / 2, 90.0, resolution))
    AZ, EL = np.meshgrid(az, el)
    u = air_direction(AZ.ravel(), EL.ravel())
    m = vehicle.model
    rows, cols = len(speeds), len(rpm_sets)
    axes_az, axes_el = (np.degrees(x) for x in azimuth_elevation(m.A))
    edges = (np.degrees(az[0]) - resolution / 2, np.degrees(az[-1]) + resolution / 2,
             np.degrees(el[0]) - resolution / 2, np.degrees(el[-1]) + resolution / 2)
    classes = ["none", "partial, rank 1", "partial, rank 2", "full"]
    status_cmap = ListedColormap(["0.85", "#f4a261", "#e9c46a", "#2a9d8f"])
    panels = {}
    for i, V in enumerate(speeds):
        for j, rpm in enumerate(rpm_sets):
            p = m.predict_vector(V * u, rpm)
            category = np.where(p.status == WindStatus.OK, 3,
                                np.where(p.status == WindStatus.PARTIAL,
                                         np.clip(p.rank, 1, 2), 0))
            sigma = np.where(p.status == WindStatus.OK, p.vector_two_sigma, np.nan)
            panels[i, j] = (category.reshape(AZ.shape), sigma.reshape(AZ.shape))
    written = []
    for kind in ("status", "two_sigma"):
        width, height = 2.6 * cols + 1.5, 1.55 * rows + 0.9
        fig, grid = plt.subplots(rows, cols, figsize=(width, height), squeeze=False,
                                 sharex=True, sharey=True)
        fig.subplots_adjust(left=0.55 / width, right=1.0 - 1.35 / width, bottom=0.5 / height,
                            top=1.0 - 0.5 / height, wspace=0.08, hspace=0.35)
        bar_axes = fig.add_axes((1.0 - 1.2 / width, 0.5 / height, 0.12 / width,
                                 1.0 - 1.0 / height))
        image = None
        for (i, j), (category, sigma) in panels.items():
            ax = grid[i, j]
            if kind == "status":
                image = ax.imshow(category, origin="lower", extent=edges, aspect="auto",
                                  cmap=status_cmap, norm=BoundaryNorm(np.arange(-0.5, 4), 4),
                                  interpolation="nearest")
            else:
                image = ax.imshow(sigma, origin="lower", extent=edges, aspect="auto",
                                  cmap="viridis", norm=LogNorm(0.02, 2.0),
                                  interpolation="nearest")
                ax.set_facecolor("0.85")
            ax.plot(axes_az, axes_el, "k+", ms=6, mew=1.2)
            ax.set_title(f"V = {speeds[i]:g} m/s, {rpm_label(rpm_sets[j])} rpm", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.set_xticks([-180, -90, 0, 90, 180])
            ax.set_yticks([-90, -45, 0, 45, 90])
        for ax in grid[-1]:
            ax.set_xlabel("azimuth [deg]", fontsize=8)
        for ax in grid[:, 0]:
            ax.set_ylabel("elevation [deg]", fontsize=8)
        if kind == "status":
            bar = fig.colorbar(image, cax=bar_axes, ticks=range(4))
            bar.ax.set_yticklabels(classes, fontsize=7)
            title = "status of the air velocity (air from azimuth, elevation; + rotor axes)"
        else:
            bar = fig.colorbar(image, cax=bar_axes)
            bar.set_label("2σ, worst direction [m/s]", fontsize=8)
            bar.ax.tick_params(labelsize=7)
            title = "predicted 2σ of the air velocity where fully observed (gray: not)"
        fig.suptitle(f"{vehicle.name}: {title}", fontsize=9)
        path = directory / f"{kind}.png"
        fig.savefig(path, dpi=72)
        plt.close(fig)
        written.append(path)
    return written


# ------------------------------------------------------------------ one point
def point_report(vehicle: Vehicle, point: OperatingPoint, p: Prediction) -> str:
    names = {int(s): s.name for s in RotorStatus}
    q = p.velocity[0]
    lines = [f"# Operating point: {vehicle.name}", "",
             f"Air from azimuth {math.degrees(point.azimuth):.1f} deg, elevation "
             f"{math.degrees(point.elevation):.1f} deg at {point.speed:g} m/s; air velocity "
             f"({q[0]:.3f}, {q[1]:.3f}, {q[2]:.3f}) m/s.", "",
             "| rotor | rpm | V_p [m/s] | J [-] | status | V_p reported [m/s] | sigma V_p "
             "[m/s] | noise sigma [m/s] | model mu [m/s] | rho [-] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for i, name in enumerate(vehicle.rotors):
        lines.append(
            f"| {name} | {point.rpm[i]:g} | {p.inflow_velocity[0, i]:.3f} | "
            f"{p.advance_ratio[0, i]:.3f} | {names[int(p.rotor_status[0, i])]} | "
            f"{p.measured_inflow_velocity[0, i]:.3f} | "
            f"{math.sqrt(p.inflow_velocity_variance[0, i]):.4g} | "
            f"{math.sqrt(p.inflow_velocity_noise_variance[0, i]):.4g} | "
            f"{p.inflow_velocity_model_error[0, i]:+.4g} | "
            f"{p.inflow_velocity_correlation[0, i]:.4f} |")
    used = [n for i, n in enumerate(vehicle.rotors) if int(p.rotors_used[0]) >> i & 1]
    e = p.estimate[0]
    cov = p.covariance[0]
    lines += ["", f"Status **{WindStatus(int(p.status[0])).name}**: rotors used "
              f"{', '.join(used) or 'none'}; their axes span {int(p.rank[0])} of the "
              f"{vehicle.model.geometry_rank} directions the fused axes span.", "",
              f"Steady-state estimate ({e[0]:.3f}, {e[1]:.3f}, {e[2]:.3f}) m/s; 2σ of the "
              f"vector (worst observed direction) {p.vector_two_sigma[0]:.4g} m/s, of the "
              f"speed {p.speed_two_sigma[0]:.4g} m/s.", "",
              "Covariance of the air velocity [m^2/s^2] (1e6: unobserved):", "", "```"]
    if p.status[0] == WindStatus.PARTIAL:  # before the covariance block
        lines[-3:-3] = ["The estimate lies in the observed directions: its components in "
                        "the unobserved ones are 0 with variance 1e6, and the speed, which "
                        "hangs on them, is reported as unobserved (variance 1e6).", ""]
    lines += ["  ".join(f"{x:12.5g}" for x in row) for row in cov]
    lines += ["```", ""]
    return "\n".join(lines)


# ---------------------------------------------------------------------- arguments
def _numbers(text: str, what: str, low: float, high: float) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ConfigError(f"{what} = {text!r}: give numbers separated by commas") from None
    if not values:
        raise ConfigError(f"{what} = {text!r}: give one or more numbers")
    for x in values:
        if not (math.isfinite(x) and low <= x <= high):
            raise ConfigError(f"{what} = {text!r}: each value must be in [{low:g}, {high:g}]")
    return values


def parse_rpm(text: str, n_rotors: int) -> list[np.ndarray]:
    """``--rpm``: comma-separated settings, each a common speed or n_rotors speeds
    joined by '/'."""
    sets = []
    for item in text.split(","):
        parts = _numbers(item.replace("/", ","), "--rpm", 1.0, 1e5)
        if len(parts) not in (1, n_rotors):
            raise ConfigError(f"--rpm: '{item}' gives {len(parts)} speeds; give one, or one "
                              f"per fused rotor ({n_rotors}) joined by '/'")
        sets.append(np.array(parts[0] if len(parts) == 1 else parts))
    return sets


def parse_point(text: str, n_rotors: int, rpm_sets) -> OperatingPoint:
    values = _numbers(text, "--point", -1e5, 1e5)
    if len(values) < 3:
        raise ConfigError(f"--point = {text!r}: give V,AZ_DEG,EL_DEG[,RPM or one RPM per "
                          "rotor]")
    V, az, el, rpm = values[0], values[1], values[2], values[3:]
    if not 0.0 <= V <= 100.0:
        raise ConfigError(f"--point: wind speed {V:g} must be in [0, 100] m/s")
    if not -90.0 <= el <= 90.0:
        raise ConfigError(f"--point: elevation {el:g} must be in [-90, 90] deg")
    if not rpm:
        if len(rpm_sets) != 1:
            raise ConfigError("--point: give the rotor speed (V,AZ_DEG,EL_DEG,RPM) or one "
                              "--rpm setting")
        rpm = list(np.broadcast_to(rpm_sets[0], (n_rotors,)))
    if len(rpm) not in (1, n_rotors) or not all(1.0 <= r <= 1e5 for r in rpm):
        raise ConfigError(f"--point: give one rotor speed or {n_rotors} (one per fused "
                          "rotor), each in [1, 1e5] rpm")
    rpm = rpm * n_rotors if len(rpm) == 1 else rpm
    return OperatingPoint(V, math.radians(az), math.radians(el), tuple(rpm))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog=PROG, description="Observability map of the wind vector for a vehicle: "
        "which air directions its rotors observe at which wind and rotor speeds, and the "
        "2-sigma the estimator would report.")
    parser.add_argument("--params-file", action="append", required=True,
                        help="ROS 2 params YAML (repeatable; later files override)")
    parser.add_argument("--speeds", default="3,5,8,10",
                        help="wind speeds [m/s], comma-separated (default 3,5,8,10)")
    parser.add_argument("--rpm", help="rotor-speed settings [rpm], comma-separated; a "
                        "setting is a common speed or one per fused rotor joined by '/' "
                        f"(default {DEFAULT_RPM})")
    parser.add_argument("--point", help="one operating point V,AZ_DEG,EL_DEG[,RPM or one "
                        "RPM per rotor]: the details")
    parser.add_argument("--at", type=float, metavar="TIME", help="the operating point of "
                        "the params files' /**/propeller_sim block at TIME [s]")
    parser.add_argument("--output-dir", help="write observability.md, status.png and "
                        "two_sigma.png here")
    parser.add_argument("--directions", type=int, default=2000,
                        help="directions on the sphere (default 2000)")
    parser.add_argument("--horizontal", type=int, default=360,
                        help="horizontal directions (default 360)")
    parser.add_argument("--resolution", type=float, default=3.0,
                        help="figure grid step [deg] (default 3)")
    args = parser.parse_args(argv)
    try:
        if args.point and args.at is not None:
            raise ConfigError("give --point or --at, not both")
        if not 10 <= args.directions <= 1_000_000 or not 4 <= args.horizontal <= 100_000:
            raise ConfigError("--directions must be in [10, 1e6], --horizontal in [4, 1e5]")
        if not 0.25 <= args.resolution <= 30.0:
            raise ConfigError("--resolution must be in [0.25, 30] deg")
        if args.at is not None:
            if not math.isfinite(args.at):
                raise ConfigError(f"--at = {args.at}: give a time [s]")
            vehicle, point, p = scenario_prediction(args.params_file, args.at)
            print(point_report(vehicle, point, p))
            return 0
        vehicle = load_vehicle(args.params_file)
        n = len(vehicle.rotors)
        speeds = _numbers(args.speeds, "--speeds", 0.0, 100.0)
        rpm_sets = parse_rpm(args.rpm or DEFAULT_RPM, n)
        if args.point:
            point = parse_point(args.point, n, rpm_sets if args.rpm else [])
            p = vehicle.model.predict(point.speed, point.azimuth, point.elevation,
                                      np.array(point.rpm))
            print(point_report(vehicle, point, p))
            return 0
        start = time.perf_counter()
        cells = survey(vehicle.model, speeds, rpm_sets, args.directions, args.horizontal)
        text = report(vehicle, args.params_file, cells, rpm_sets, args.directions,
                      args.horizontal)
        print(text)
        if args.output_dir:
            out = Path(args.output_dir)
            out.mkdir(parents=True, exist_ok=True)
            (out / "observability.md").write_text(
                text + "\n![status](status.png)\n\n![2-sigma](two_sigma.png)\n")
            written = figures(vehicle, speeds, rpm_sets, out, args.resolution)
            print(f"{PROG}: wrote {out / 'observability.md'}, "
                  + ", ".join(str(w) for w in written), file=sys.stderr)
        print(f"{PROG}: {len(cells)} cells in {time.perf_counter() - start:.1f} s",
              file=sys.stderr)
    except (ConfigError, OSError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
