// The CasADi variant of the derivative rows (bench/pinocchio/run.sh): traces Pinocchio's rnea,
// aba and computeGeneralizedGravity templates on casadi::SX for the robot of model.txt, takes
// CasADi's `jacobian` of each, and writes C code (CasADi's code generator, `cse` on, as
// gen_casadi.cpp) for
//   pin_rnea_derivatives(q, v, a)  -> (dtau_dq, dtau_dv)          [nq x nq each, dense]
//   pin_aba_derivatives(q, v, tau) -> (ddq_dq, ddq_dv, ddq_dtau)  ddq_dtau = Minv
//   pin_gravity_derivative(q)      -> dg_dq
// into OUT_DIR/pin_casadi_derivatives.c (+ .h), and prints the operation counts as JSON.
//
// Usage: gen_casadi_derivatives MODEL.txt OUT_DIR
#include <pinocchio/autodiff/casadi.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/aba.hpp>

#include <casadi/casadi.hpp>
#include <casadi/config.h>

#include <cstdio>
#include <string>

#include "model.hpp"

typedef casadi::SX ADScalar;
typedef pin::ModelTpl<ADScalar> ADModel;
typedef pin::DataTpl<ADScalar> ADData;
typedef Eigen::Matrix<ADScalar, Eigen::Dynamic, 1> ADVector;

static ADVector to_eigen(const casadi::SX & x) {
  ADVector v(x.size1());
  for (casadi_int i = 0; i < x.size1(); ++i) v[i] = x(i);
  return v;
}

static casadi::SX to_sx(const ADVector & v) {
  casadi::SX x(v.size(), 1);
  pin::casadi::copy(v, x);
  return x;
}

static void print_counts(const casadi::Function & f, bool last) {
  long ops = 0, trig = 0, constants = 0;
  for (casadi_int k = 0; k < f.n_instructions(); ++k) {
    const casadi_int id = f.instruction_id(k);
    if (id == casadi::OP_INPUT || id == casadi::OP_OUTPUT) continue;
    if (id == casadi::OP_CONST) { ++constants; continue; }
    ++ops;
    if (id == casadi::OP_SIN || id == casadi::OP_COS) ++trig;
  }
  std::printf("    \"%s\": {\"operations\": %ld, \"sin_cos\": %ld, \"constants\": %ld, \"instructions\": %lld}%s\n",
              f.name().c_str(), ops, trig, constants, (long long)f.n_instructions(), last ? "" : ",");
}

int main(int argc, char ** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s MODEL.txt OUT_DIR\n", argv[0]);
    return 2;
  }
  const pin::Model model = build_model(argv[1]);
  const std::string out_dir = argv[2];
  const int nq = model.nq;
  const ADModel ad_model = model.cast<ADScalar>();
  ADData ad_data(ad_model);

  const casadi::SX q = casadi::SX::sym("q", nq), v = casadi::SX::sym("v", nq), a = casadi::SX::sym("a", nq);
  const casadi::SX tau = casadi::SX::sym("tau", nq);
  const ADVector q_ad = to_eigen(q), v_ad = to_eigen(v), a_ad = to_eigen(a), tau_ad = to_eigen(tau);

  const casadi::SX rnea = to_sx(pin::rnea(ad_model, ad_data, q_ad, v_ad, a_ad));
  const casadi::SX ddq = to_sx(pin::aba(ad_model, ad_data, q_ad, v_ad, tau_ad));
  const casadi::SX g = to_sx(pin::computeGeneralizedGravity(ad_model, ad_data, q_ad));

  using casadi::SX;
  const casadi::Dict opts{{"cse", true}};
  const casadi::Function rnea_d("pin_rnea_derivatives", {q, v, a},
                                {SX::densify(SX::jacobian(rnea, q)), SX::densify(SX::jacobian(rnea, v))},
                                {"q", "v", "a"}, {"dtau_dq", "dtau_dv"}, opts);
  const casadi::Function aba_d("pin_aba_derivatives", {q, v, tau},
                               {SX::densify(SX::jacobian(ddq, q)), SX::densify(SX::jacobian(ddq, v)),
                                SX::densify(SX::jacobian(ddq, tau))},
                               {"q", "v", "tau"}, {"ddq_dq", "ddq_dv", "ddq_dtau"}, opts);
  const casadi::Function g_d("pin_gravity_derivative", {q}, {SX::densify(SX::jacobian(g, q))}, {"q"},
                             {"dg_dq"}, opts);

  casadi::CodeGenerator cg("pin_casadi_derivatives.c", casadi::Dict{{"with_header", true}});
  cg.add(rnea_d);
  cg.add(aba_d);
  cg.add(g_d);
  cg.generate(out_dir + "/");

  std::printf("{\n  \"casadi_version\": \"%s\",\n  \"functions\": {\n", CASADI_VERSION_STRING);
  print_counts(rnea_d, false);
  print_counts(aba_d, false);
  print_counts(g_d, true);
  std::printf("  }\n}\n");
  return 0;
}
