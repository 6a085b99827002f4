"""The paper's two-rotor test stand as a params file, for tests and examples.

``PAPER_PARAMS`` is the content of the repository's ``config/paper.yaml`` (Table 1,
the Fig. 7 scenario) as a string, so that package tests can use the paper's rig
without reading files outside their package (a test in the repository checks that the
two resolve to the same parameters). :func:`write_paper_params` writes it to a file.
"""

from __future__ import annotations

from pathlib import Path

PAPER_PARAMS = """\
/**:
  ros__parameters:
    sample_period: 0.001
    forgetting_factor: 0.995
    air_density: 1.2
    body_frame: "base_link"
    rotor_names: ["rotor1", "rotor2"]
    rotor1:
      axis: [0.9014551171122457, -0.4328725815204139, 0.0]
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
    rotor2:
      axis: [0.9014551171122457, 0.4328725815204139, 0.0]
      inertia: 1.0e-4
      viscous_friction: 1.7e-6
      coulomb_friction: 3.8e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005

/**/fusion:
  ros__parameters:
    rotors: ["rotor1", "rotor2"]
    dead_zone: 0.5
    sensitivity_gain: 1.0
    sensitivity_phase: 0.0
    initial_covariance: 100.0
    notch_enabled: false

/**/propeller_sim:
  ros__parameters:
    duration: 10.0
    rate_factor: 1.0
    seed: 0
    wind:
      speed: {times: [0.0, 2.0], values: [0.0, 5.0], interpolation: "step"}
      angle: {times: [0.0, 6.0], values: [0.17453292519943295, 0.2617993877991494],
              interpolation: "step"}
    speed_command: {times: [0.0], values: [2500.0], interpolation: "step"}
"""


def write_paper_params(directory: str | Path, name: str = "paper.yaml") -> Path:
    """Write :data:`PAPER_PARAMS` to ``directory/name`` and return the path."""
    path = Path(directory) / name
    path.write_text(PAPER_PARAMS)
    return path
