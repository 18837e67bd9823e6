# Table VI "With the tiny terms in the Jacobians": keep the plane-parameter
# error terms (from IMU pose and extrinsic errors) that eqs. (11), (13) drop.
# The terms exist only for the paper's algebraic plane fit (IV.B, A m = -1):
# with the base's total-least-squares fit they vanish identically (envelope
# theorem, lidar/plane_point_ba_factor.h), so this variant sets the algebraic
# fit and is compared with `algebraic_fit` (the same fit without the terms).
# Both are variants of the paper's thickness residual.
measurement:
  formulation: thickness
  plane_fit: algebraic
  jacobian: with_plane_terms
