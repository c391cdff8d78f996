// Times the C code that gen_casadi_derivatives wrote (the Jacobians of Pinocchio's rnea, aba
// and gravity traced through CasADi) on the same states as derivatives.cpp, and writes the
// derivatives at the first NCHECK states (row-major) for the check.
//
// Usage: timing_casadi_derivatives NQ STATES.txt CHECK_OUT.json NCHECK [SECONDS_PER_FUNCTION]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "timer.hpp"
#include "pin_casadi_derivatives.h"

// CasADi writes dense matrices column-major.
static void write_matrix(std::ofstream & out, const char * name, const std::vector<double> & m, int n, bool first) {
  out << (first ? "" : ", ") << "\"" << name << "\": [";
  for (int i = 0; i < n; ++i) {
    out << (i ? ", " : "") << "[";
    for (int j = 0; j < n; ++j) out << (j ? ", " : "") << m[j * n + i];
    out << "]";
  }
  out << "]";
}

int main(int argc, char ** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s NQ STATES.txt CHECK_OUT.json NCHECK [SECONDS_PER_FUNCTION]\n", argv[0]);
    return 2;
  }
  const int nq = std::atoi(argv[1]);
  const std::vector<State> states = read_states(argv[2], nq);
  const int ncheck = std::min<int>(std::atoi(argv[4]), (int)states.size());
  const double seconds = argc > 5 ? std::atof(argv[5]) : 2.0;
  if (pin_rnea_derivatives_SZ_IW > 0 || pin_aba_derivatives_SZ_IW > 0 || pin_gravity_derivative_SZ_IW > 0) {
    std::fprintf(stderr, "timing_casadi_derivatives: integer work arrays not supported\n");
    return 2;
  }
  const size_t nn = (size_t)nq * nq;
  std::vector<double> dq(nn), dv(nn), dtau(nn), dg(nn);
  std::vector<double> w(std::max({(long long)pin_rnea_derivatives_SZ_W, (long long)pin_aba_derivatives_SZ_W,
                                  (long long)pin_gravity_derivative_SZ_W, 1LL}));
  auto rnea_d = [&](const State & s) {
    const double * arg[3] = {s.q.data(), s.v.data(), s.a.data()};
    double * res[2] = {dq.data(), dv.data()};
    pin_rnea_derivatives(arg, res, nullptr, w.data(), 0);
    return dq[nn - 1] + dv[nn - 1];
  };
  auto aba_d = [&](const State & s) {
    const double * arg[3] = {s.q.data(), s.v.data(), s.tau.data()};
    double * res[3] = {dq.data(), dv.data(), dtau.data()};
    pin_aba_derivatives(arg, res, nullptr, w.data(), 0);
    return dq[nn - 1] + dv[nn - 1] + dtau[nn - 1];
  };
  auto gravity_d = [&](const State & s) {
    const double * arg[1] = {s.q.data()};
    double * res[1] = {dg.data()};
    pin_gravity_derivative(arg, res, nullptr, w.data(), 0);
    return dg[nn - 1];
  };

  {
    std::ofstream out(argv[3]);
    out.precision(17);
    out << "[";
    for (int k = 0; k < ncheck; ++k) {
      out << (k ? ",\n" : "\n") << "{";
      rnea_d(states[k]);
      write_matrix(out, "dtau_dq", dq, nq, true);
      write_matrix(out, "dtau_dv", dv, nq, false);
      gravity_d(states[k]);
      write_matrix(out, "dg_dq", dg, nq, false);
      aba_d(states[k]);
      write_matrix(out, "ddq_dq", dq, nq, false);
      write_matrix(out, "ddq_dv", dv, nq, false);
      write_matrix(out, "Minv", dtau, nq, false);
      out << "}";
    }
    out << "\n]\n";
  }

  const Timing a = time_it(states, seconds, rnea_d);
  const Timing b = time_it(states, seconds, aba_d);
  const Timing c = time_it(states, seconds, gravity_d);
  std::printf("{\n  \"states\": %zu,\n  \"ns_per_call\": {\n", states.size());
  std::printf("    \"casadi_rnea_derivatives\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld},\n", a.median_ns, a.min_ns, a.calls);
  std::printf("    \"casadi_aba_derivatives\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld},\n", b.median_ns, b.min_ns, b.calls);
  std::printf("    \"casadi_gravity_derivatives\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld}\n", c.median_ns, c.min_ns, c.calls);
  std::printf("  }\n}\n");
  return 0;
}
