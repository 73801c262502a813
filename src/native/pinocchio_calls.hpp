// The Pinocchio calls of the loops and the bindings, behind plain (non-template) functions.
//
// libpinocchio_default holds explicit instantiations of Pinocchio's algorithms for VectorXd arguments
// (ABA for Eigen::Ref<const VectorXd>); a call with any other argument type, an Eigen expression such
// as (h / 2) * u for instance, instantiates the whole algorithm again in the caller's translation unit
// (a minute of compile time each).  Here every call has exactly the instantiated types, and the boost
// serialization of the model, the heaviest header of all, is compiled once, in pinocchio_calls.cpp.
#pragma once

#include <string>

#include <Eigen/Core>

#include <pinocchio/multibody.hpp>

namespace gid {

// The model from Pinocchio's own serialization (Model.saveToString in Python); std::invalid_argument on bad text.
pinocchio::Model load_model(const std::string& text);

// u_dot = ABA(q, u, F) (Pinocchio's aba), written into acc.
void aba(const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& u,
         const Eigen::VectorXd& F, Eigen::VectorXd& acc);

// M(q) from CRBA, both triangles filled, written into M.
void mass_matrix(const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q, Eigen::MatrixXd& M);

// n = C(q, u) u + G(q): RNEA at zero acceleration (nonLinearEffects).
void nonlinear_effects(const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& u, Eigen::VectorXd& n);

// q_out = integrate(q, v) (Pinocchio's integrate: a configuration moved along the tangent vector v).
void integrate(const pinocchio::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
               Eigen::VectorXd& q_out);

}  // namespace gid
