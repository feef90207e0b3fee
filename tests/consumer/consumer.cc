// A program outside the project that links the installed slds package.
#include <iostream>

#include "slds/models/affine_state_space.h"

int main() {
  slds::AffineStateSpace model(2, 1);
  model.A << 0.9, 0.1, 0.0, 0.8;
  model.b << 0.1, 0.0;
  model.C << 1.0, 0.0;
  std::string error;
  if (!model.IsValid(&error)) {
    std::cerr << error << "\n";
    return 1;
  }
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd y = slds::Simulate(model, x0, 5);
  // y[1] = C (A x0 + b) = 0.1.
  std::cout << "y(1) = " << y(0, 1) << "\n";
  return std::abs(y(0, 1) - 0.1) < 1e-12 ? 0 : 1;
}
