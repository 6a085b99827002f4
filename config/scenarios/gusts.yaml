# Overlay: 5 m/s from 1 s with Dryden turbulence (sigma 0.5 m/s, L = 20 m) and a slow
# sweep of the airflow angle from -20 to 20 deg.
/**/propeller_sim:
  ros__parameters:
    duration: 20.0
    wind:
      speed: {times: [0.0, 1.0], values: [0.0, 5.0], interpolation: "step"}
      angle: {times: [0.0, 2.0, 18.0], values: [-0.3490658503988659, -0.3490658503988659,
              0.3490658503988659], interpolation: "linear"}
      gust: {type: "dryden", amplitude: 0.5, length_scale: 20.0, seed: 1}
