# The paper's BA-LINS plane fit (IV.B, the overdetermined linear equation
# A m = -1) with the paper's Jacobians (no tiny terms) and its thickness
# residual: the reference for `tiny_terms`. The thickness formulation
# otherwise uses the total-least-squares fit.
measurement:
  formulation: thickness
  plane_fit: algebraic
