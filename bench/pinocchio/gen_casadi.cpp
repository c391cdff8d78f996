// Optional CasADi variant for bench/pinocchio/run.sh: traces Pinocchio's templates on
// casadi::SX for the robot of model.txt and writes C code (CasADi's code generator) for
//   pin_crba_nle(q, v) -> (M [nq x nq, dense, both triangles], nle [nq])   one function
//   pin_rnea(q, v, a)  -> tau [nq]
//   pin_crba(q)        -> M                                               (M alone)
//   pin_aba(q, v, tau) -> ddq [nq]      forward dynamics (aba, LOCAL convention, the default)
//   pin_gravity(q)     -> g [nq]        computeGeneralizedGravity
// into OUT_DIR/pin_casadi.c (+ .h), and prints the operation counts as JSON.
//
// Usage: gen_casadi MODEL.txt OUT_DIR
//
// Only the generated C is timed, so this program needs no optimisation.
#include <pinocchio/autodiff/casadi.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/aba.hpp>

#include <casadi/casadi.hpp>
#include <casadi/config.h>

#include <cstdio>
#include <map>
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

// Operation count of an SX function: its instructions less inputs, outputs and constants.
static void print_counts(const casadi::Function & f, bool last) {
  long ops = 0, trig = 0, constants = 0;
  std::map<long, long> by_op;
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
  const casadi::SX tau_in = casadi::SX::sym("tau", nq);
  const ADVector q_ad = to_eigen(q), v_ad = to_eigen(v), a_ad = to_eigen(a), tau_in_ad = to_eigen(tau_in);

  pin::crba(ad_model, ad_data, q_ad);
  Eigen::Matrix<ADScalar, Eigen::Dynamic, Eigen::Dynamic> M_ad = ad_data.M;
  for (int i = 0; i < nq; ++i)
    for (int j = 0; j < i; ++j) M_ad(i, j) = M_ad(j, i);
  const ADVector nle_ad = pin::nonLinearEffects(ad_model, ad_data, q_ad, v_ad);
  const ADVector tau_ad = pin::rnea(ad_model, ad_data, q_ad, v_ad, a_ad);
  const ADVector ddq_ad = pin::aba(ad_model, ad_data, q_ad, v_ad, tau_in_ad);
  const ADVector g_ad = pin::computeGeneralizedGravity(ad_model, ad_data, q_ad);

  casadi::SX M(nq, nq), nle(nq, 1), tau(nq, 1), ddq(nq, 1), g(nq, 1);
  pin::casadi::copy(M_ad, M);
  pin::casadi::copy(nle_ad, nle);
  pin::casadi::copy(tau_ad, tau);
  pin::casadi::copy(ddq_ad, ddq);
  pin::casadi::copy(g_ad, g);

  const casadi::Dict opts{{"cse", true}};
  const casadi::Function crba_nle("pin_crba_nle", {q, v}, {casadi::SX::densify(M), casadi::SX::densify(nle)},
                                  {"q", "v"}, {"M", "nle"}, opts);
  const casadi::Function rnea("pin_rnea", {q, v, a}, {casadi::SX::densify(tau)}, {"q", "v", "a"}, {"tau"}, opts);
  // M alone too, for the crba row of the table.
  const casadi::Function crba("pin_crba", {q}, {casadi::SX::densify(M)}, {"q"}, {"M"}, opts);
  const casadi::Function aba("pin_aba", {q, v, tau_in}, {casadi::SX::densify(ddq)}, {"q", "v", "tau"}, {"ddq"},
                             opts);
  const casadi::Function gravity("pin_gravity", {q}, {casadi::SX::densify(g)}, {"q"}, {"g"}, opts);

  casadi::CodeGenerator cg("pin_casadi.c", casadi::Dict{{"with_header", true}});
  cg.add(crba_nle);
  cg.add(rnea);
  cg.add(crba);
  cg.add(aba);
  cg.add(gravity);
  cg.generate(out_dir + "/");

  std::printf("{\n  \"casadi_version\": \"%s\",\n  \"functions\": {\n", CASADI_VERSION_STRING);
  print_counts(crba_nle, false);
  print_counts(rnea, false);
  print_counts(crba, false);
  print_counts(aba, false);
  print_counts(gravity, true);
  std::printf("  }\n}\n");
  return 0;
}
