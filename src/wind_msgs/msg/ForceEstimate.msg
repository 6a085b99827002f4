# Aerodynamic force of the air on the body, with its covariance, published by fusion_node
# on "wind/force/estimate" beside the geometry_msgs/WrenchStamped "wind/force" (same
# numbers, same stamp; its torque is 0, not estimated), one per wind estimate. All
# numbers are finite; when status is not STATUS_OK read it first.
#   D_k = 1/2 rho (C_d A)_k |v| v_k,   k = x, y, z (body frame)
# with v the fused air velocity relative to the body (WindEstimate.velocity: where the air
# goes, so the force pushes the body the way the air moves) and the drag areas
# (C_d A)_k of parameter drag_areas.

# status: that of the wind estimate it comes from (WindEstimate.STATUS_*, same meanings).
uint8 status

# stamp: the wind estimate's; frame_id: the body frame (REP-103).
std_msgs/Header header

# Force of the air on the body [N], body frame.
geometry_msgs/Vector3 force

# Covariance of force, row-major 3x3 [N^2], from WindEstimate.velocity_covariance to
# second order; each variance at most 1e6 (an unobserved direction of the air velocity
# gives an unobserved force), correlations kept.
float64[9] force_covariance
