// Pinocchio's analytical derivatives for dynsimp's comparison (bench/pinocchio/run.sh, the
// derivative rows): times computeRNEADerivatives (dtau/dq, dtau/dv), computeABADerivatives
// (ddq/dq, ddq/dv, Minv, at the state's torque) and computeGeneralizedGravityDerivatives
// over the states of states.txt, prints the timings as JSON on stdout, and writes the
// derivatives at the first NCHECK states (row-major, row = output, column = input) into a
// JSON file for the agreement check (derivatives.py).
//
// Usage: derivatives MODEL.txt STATES.txt CHECK_OUT.json NCHECK [SECONDS_PER_FUNCTION]
//
// Compiled header-only, like timing.cpp.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "model.hpp"
#include "timer.hpp"

// Both algorithms fill the upper triangle of M or Minv only.
template <class Matrix> static void fill_lower(Matrix & M) {
  M.template triangularView<Eigen::StrictlyLower>() = M.transpose().template triangularView<Eigen::StrictlyLower>();
}

template <class Matrix>
static void write_matrix(std::ofstream & out, const char * name, const Matrix & m, bool first) {
  out << (first ? "" : ", ") << "\"" << name << "\": [";
  for (int i = 0; i < m.rows(); ++i) {
    out << (i ? ", " : "") << "[";
    for (int j = 0; j < m.cols(); ++j) out << (j ? ", " : "") << m(i, j);
    out << "]";
  }
  out << "]";
}

static void write_check(const char * path, const pin::Model & model, pin::Data & data,
                        const std::vector<State> & states, int ncheck) {
  std::ofstream out(path);
  out.precision(17);
  out << "[";
  for (int k = 0; k < ncheck; ++k) {
    const State & s = states[k];
    out << (k ? ",\n" : "\n") << "{";
    pin::computeRNEADerivatives(model, data, s.q, s.v, s.a);
    write_matrix(out, "dtau_dq", data.dtau_dq, true);
    write_matrix(out, "dtau_dv", data.dtau_dv, false);
    Eigen::MatrixXd dg = Eigen::MatrixXd::Zero(model.nv, model.nv);
    pin::computeGeneralizedGravityDerivatives(model, data, s.q, dg);
    write_matrix(out, "dg_dq", dg, false);
    pin::computeABADerivatives(model, data, s.q, s.v, s.tau);
    fill_lower(data.Minv);
    write_matrix(out, "ddq_dq", data.ddq_dq, false);
    write_matrix(out, "ddq_dv", data.ddq_dv, false);
    write_matrix(out, "Minv", data.Minv, false);
    out << "}";
  }
  out << "\n]\n";
}

static bool g_first = true;
static void report(const char * name, const Timing & t) {
  std::printf("%s    \"%s\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld}",
              g_first ? "" : ",\n", name, t.median_ns, t.min_ns, t.calls);
  std::fflush(stdout);
  g_first = false;
}

int main(int argc, char ** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s MODEL.txt STATES.txt CHECK_OUT.json NCHECK [SECONDS_PER_FUNCTION]\n", argv[0]);
    return 2;
  }
  const pin::Model model = build_model(argv[1]);
  const int nq = model.nq;
  const std::vector<State> states = read_states(argv[2], nq);
  const int ncheck = std::min<int>(std::atoi(argv[4]), (int)states.size());
  const double seconds = argc > 5 ? std::atof(argv[5]) : 2.0;
  pin::Data data(model);

  write_check(argv[3], model, data, states, ncheck);

  std::printf("{\n  \"pinocchio_version\": \"%s\",\n  \"states\": %zu,\n  \"ns_per_call\": {\n",
              PINOCCHIO_VERSION, states.size());
  report("rnea_derivatives", time_it(states, seconds, [&](const State & s) {
    pin::computeRNEADerivatives(model, data, s.q, s.v, s.a);
    return data.dtau_dq(nq - 1, 0) + data.dtau_dv(nq - 1, 0); }));
  // with Minv's lower triangle filled, as dynsimp returns the whole matrix
  report("aba_derivatives", time_it(states, seconds, [&](const State & s) {
    pin::computeABADerivatives(model, data, s.q, s.v, s.tau);
    fill_lower(data.Minv);
    return data.ddq_dq(nq - 1, 0) + data.ddq_dv(nq - 1, 0) + data.Minv(nq - 1, 0); }));
  Eigen::MatrixXd dg = Eigen::MatrixXd::Zero(nq, nq);
  report("gravity_derivatives", time_it(states, seconds, [&](const State & s) {
    pin::computeGeneralizedGravityDerivatives(model, data, s.q, dg);
    return dg(nq - 1, 0); }));
  std::printf("\n  }\n}\n");
  return 0;
}
