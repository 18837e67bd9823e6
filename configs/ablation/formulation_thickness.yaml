# Table VI, one column per formulation: the paper's residual, the plane
# thickness (eqs. 9-13) with Gauss-Newton; the base (proposed) uses plane
# landmarks (docs/design.md, "The plane-point BA formulations").
measurement:
  formulation: thickness
