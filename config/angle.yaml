# Overlay: the observer measures the accumulated encoder angle instead of the
# driver's differentiated speed (method.md section 7). Use after paper.yaml:
#   wind_stack --params-file config/paper.yaml --params-file config/angle.yaml
/**/observer:
  ros__parameters:
    measurement: "angle"
    poles: [12.0, 105.0, 400.0]     # the paper's two, and one for the added angle state
