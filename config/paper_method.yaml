# Overlay: the paper's exact method (method.md): the observer measures the driver's
# speed with poles at 12 and 105 rad/s (section 2), and the fusion is the two-rotor
# RLS on the airflow angle (eqs. 18-29). Use it after config/paper.yaml to reproduce
# the paper's results:
#   wind_stack --params-file config/paper.yaml --params-file config/paper_method.yaml
# The defaults (no overlay) are better (README, "Accuracy", docs/accuracy.md): the
# observer measures the encoder angle, which the quantisation of a differentiated
# speed cannot match, and the fusion solves for the air velocity vector from every
# rotor, weighted by each rotor's V_p variance (the RLS averages the angle only, so
# its speed from eq. 29 carries each sample's V_p noise).
/**/observer:
  ros__parameters:
    measurement: "speed"
    poles: [12.0, 105.0]            # [rad/s], the paper's

/**/fusion:
  ros__parameters:
    method: "paper_rls"
