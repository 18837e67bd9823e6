// A factor whose whitened residual and Jacobians are scaled by sqrt(weight),
// so that its information (J^T J) and its cost count `weight` times. With a
// Huber loss of threshold delta on the original, use delta * sqrt(weight) on
// the scaled one: rho'(w s) = w rho(s), the same inlier / outlier split and
// exactly `weight` times the robust cost.
//
// The estimator marginalizes its LiDAR factors through it
// (OptimizationOptions::lidar_prior_weight).
#pragma once

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "solver/factor.h"

namespace balins {

class ScaledFactor final : public Factor {
 public:
  ScaledFactor(std::shared_ptr<const Factor> inner, double weight)
      : Factor(checked(inner).residualSize(), checked(inner).tangentSizes()), inner_(std::move(inner)) {
    if (!(weight > 0.0) || !std::isfinite(weight)) {
      throw std::invalid_argument("ScaledFactor: weight must be finite and > 0");
    }
    scale_ = std::sqrt(weight);
  }

  bool evaluate(const double* const* parameters, double* residuals, double** jacobians) const override {
    if (!inner_->evaluate(parameters, residuals, jacobians)) return false;
    const int m = residualSize();
    for (int i = 0; i < m; ++i) residuals[i] *= scale_;
    if (jacobians != nullptr) {
      for (int b = 0; b < numBlocks(); ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int i = 0; i < m * tangentSizes()[b]; ++i) jacobians[b][i] *= scale_;
      }
    }
    return true;
  }

  std::string typeName() const override { return "scaled_" + inner_->typeName(); }

 private:
  static const Factor& checked(const std::shared_ptr<const Factor>& f) {
    if (!f) throw std::invalid_argument("ScaledFactor: null factor");
    return *f;
  }
  std::shared_ptr<const Factor> inner_;
  double scale_ = 1.0;
};

}  // namespace balins
