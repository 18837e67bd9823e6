# Table VI, one column per formulation: the paper's thickness residual with
# its second-order curvature (PSD) added to the solver's Hessian.
measurement:
  formulation: thickness_curvature
