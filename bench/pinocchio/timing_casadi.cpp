// Times the C code that gen_casadi wrote (Pinocchio traced through CasADi), on the same
// states as timing.cpp, and writes M, H, tau, G and aba's acceleration (at the state's
// torque) at the first NCHECK states for the check.
//
// Usage: timing_casadi NQ STATES.txt CHECK_OUT.json NCHECK [SECONDS_PER_FUNCTION]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "timer.hpp"
#include "pin_casadi.h"

int main(int argc, char ** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s NQ STATES.txt CHECK_OUT.json NCHECK [SECONDS_PER_FUNCTION]\n", argv[0]);
    return 2;
  }
  const int nq = std::atoi(argv[1]);
  const std::vector<State> states = read_states(argv[2], nq);
  const int ncheck = std::min<int>(std::atoi(argv[4]), (int)states.size());
  const double seconds = argc > 5 ? std::atof(argv[5]) : 2.0;
  if (pin_crba_nle_SZ_IW > 0 || pin_rnea_SZ_IW > 0 || pin_crba_SZ_IW > 0 || pin_aba_SZ_IW > 0 ||
      pin_gravity_SZ_IW > 0) {
    std::fprintf(stderr, "timing_casadi: integer work arrays not supported\n");
    return 2;
  }
  std::vector<double> M(nq * nq), H(nq), tau(nq), ddq(nq), G(nq);
  std::vector<double> w(std::max({(long long)pin_crba_nle_SZ_W, (long long)pin_rnea_SZ_W,
                                  (long long)pin_crba_SZ_W, (long long)pin_aba_SZ_W,
                                  (long long)pin_gravity_SZ_W, 1LL}));

  auto crba_nle = [&](const State & s) {
    const double * arg[2] = {s.q.data(), s.v.data()};
    double * res[2] = {M.data(), H.data()};
    pin_crba_nle(arg, res, nullptr, w.data(), 0);
    return M[nq * nq - 1] + H[0];
  };
  auto crba = [&](const State & s) {
    const double * arg[1] = {s.q.data()};
    double * res[1] = {M.data()};
    pin_crba(arg, res, nullptr, w.data(), 0);
    return M[nq * nq - 1];
  };
  auto rnea = [&](const State & s) {
    const double * arg[3] = {s.q.data(), s.v.data(), s.a.data()};
    double * res[1] = {tau.data()};
    pin_rnea(arg, res, nullptr, w.data(), 0);
    return tau[0];
  };
  auto aba = [&](const State & s) {
    const double * arg[3] = {s.q.data(), s.v.data(), s.tau.data()};
    double * res[1] = {ddq.data()};
    pin_aba(arg, res, nullptr, w.data(), 0);
    return ddq[0];
  };
  auto gravity = [&](const State & s) {
    const double * arg[1] = {s.q.data()};
    double * res[1] = {G.data()};
    pin_gravity(arg, res, nullptr, w.data(), 0);
    return G[0];
  };

  {
    std::ofstream out(argv[3]);
    out.precision(17);
    out << "[";
    for (int k = 0; k < ncheck; ++k) {
      crba_nle(states[k]);
      rnea(states[k]);
      aba(states[k]);
      gravity(states[k]);
      out << (k ? ",\n" : "\n") << "{\"M\": [";
      for (int i = 0; i < nq; ++i) {
        out << (i ? ", " : "") << "[";
        for (int j = 0; j < nq; ++j) out << (j ? ", " : "") << M[j * nq + i]; // column-major
        out << "]";
      }
      out << "], \"H\": [";
      for (int i = 0; i < nq; ++i) out << (i ? ", " : "") << H[i];
      out << "], \"tau\": [";
      for (int i = 0; i < nq; ++i) out << (i ? ", " : "") << tau[i];
      out << "], \"G\": [";
      for (int i = 0; i < nq; ++i) out << (i ? ", " : "") << G[i];
      out << "], \"forward_dynamics\": [";
      for (int i = 0; i < nq; ++i) out << (i ? ", " : "") << ddq[i];
      out << "]}";
    }
    out << "\n]\n";
  }

  const Timing a = time_it(states, seconds, crba);
  const Timing b = time_it(states, seconds, crba_nle);
  const Timing c = time_it(states, seconds, rnea);
  const Timing d = time_it(states, seconds, aba);
  const Timing e = time_it(states, seconds, gravity);
  std::printf("{\n  \"states\": %zu,\n  \"ns_per_call\": {\n", states.size());
  std::printf("    \"casadi_crba\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld},\n", a.median_ns, a.min_ns, a.calls);
  std::printf("    \"casadi_crba+nle\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld},\n", b.median_ns, b.min_ns, b.calls);
  std::printf("    \"casadi_rnea\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld},\n", c.median_ns, c.min_ns, c.calls);
  std::printf("    \"casadi_aba\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld},\n", d.median_ns, d.min_ns, d.calls);
  std::printf("    \"casadi_gravity\": {\"median\": %.2f, \"min\": %.2f, \"calls\": %ld}\n", e.median_ns, e.min_ns, e.calls);
  std::printf("  }\n}\n");
  return 0;
}
