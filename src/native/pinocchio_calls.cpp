#include "pinocchio_calls.hpp"

#include <stdexcept>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

namespace gid {

pinocchio::Model load_model(const std::string& text) {
  pinocchio::Model model;
  try {
    model.loadFromString(text);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("gid_pin._native: cannot read the model: ") + e.what());
  }
  return model;
}

void aba(const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& u,
         const Eigen::VectorXd& F, Eigen::VectorXd& acc) {
  using Ref = Eigen::Ref<const Eigen::VectorXd>;  // the argument type of the instantiation in libpinocchio
  acc = pinocchio::aba(model, data, Ref(q), Ref(u), Ref(F));
}

void mass_matrix(const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q, Eigen::MatrixXd& M) {
  using Ref = Eigen::Ref<const Eigen::VectorXd>;
  M = pinocchio::crba(model, data, Ref(q));
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
}

void nonlinear_effects(const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& u, Eigen::VectorXd& n) {
  n = pinocchio::nonLinearEffects(model, data, q, u);
}

void integrate(const pinocchio::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
               Eigen::VectorXd& q_out) {
  pinocchio::integrate(model, q, v, q_out);
}

}  // namespace gid
