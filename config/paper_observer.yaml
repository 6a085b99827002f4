# Overlay: the paper's exact observer (method.md section 2): the driver's speed as the
# measurement and the poles at 12 and 105 rad/s. Use it after config/paper.yaml to
# reproduce the paper's results:
#   wind_stack --params-file config/paper.yaml --params-file config/paper_observer.yaml
# The defaults (no overlay) measure the encoder angle instead, which the quantisation of
# a differentiated speed cannot match (README, "Accuracy").
/**/observer:
  ros__parameters:
    measurement: "speed"
    poles: [12.0, 105.0]            # [rad/s], the paper's
