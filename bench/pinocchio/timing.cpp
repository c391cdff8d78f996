// Pinocchio timing program for dynsimp's comparison (bench/pinocchio/run.sh).
//
// Builds a pinocchio::Model from model.txt (Khalil modified DH + standard inertial parameters,
// written by prepare.py), times crba / nonLinearEffects / crba + nonLinearEffects / rnea /
// aba / computeGeneralizedGravity / computeJointTorqueRegressor over the states of states.txt,
// prints the timings as JSON on stdout and writes M, H, tau, G, aba's acceleration (at the
// state's torque) and the regressor's torque Y pi at the first NCHECK states into a JSON file
// for the agreement check with `dynsimp eval`.
//
// Usage: timing MODEL.txt STATES.txt CHECK_OUT.json NCHECK [SECONDS_PER_FUNCTION]
//
// Compiled header-only (without PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), so that every
// algorithm is instantiated here with -O3 -march=native rather than taken from the wheel's
// generic libpinocchio_default.so.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/regressor.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "model.hpp"
#include "timer.hpp"

// crba fills the upper triangle only.
static void fill_lower(Eigen::MatrixXd & M) {
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
}

static void write_check(const char * path, const pin::Model & model, pin::Data & data,
                        const std::vector<State> & states, int ncheck) {
  const int nq = model.nq;
  // Pinocchio's standard dynamic parameters, 10 per body: tau = Y(q, v, a) pi
  Eigen::VectorXd pi(10 * (model.njoints - 1));
  for (pin::JointIndex i = 1; i < (pin::JointIndex)model.njoints; ++i)
    pi.segment<10>(10 * (i - 1)) = model.inertias[i].toDynamicParameters();
  std::ofstream out(path);
  out.precision(17);
  out << "[";
  for (int k = 0; k < ncheck; ++k) {
    const State & s = states[k];
    pin::crba(model, data, s.q);
    Eigen::MatrixXd M = data.M;
    fill_lower(M);
    const Eigen::VectorXd H = pin::nonLinearEffects(model, data, s.q, s.v);
    const Eigen::VectorXd tau = pin::rnea(model, data, s.q, s.v, s.a);
    const Eigen::VectorXd G = pin::computeGeneralizedGravity(model, data, s.q);
    // forward dynamics at the state's torque (dynsimp eval's `forward_dynamics` of that tau)
    const Eigen::VectorXd ddq = pin::aba(model, data, s.q, s.v, s.tau);
    const Eigen::VectorXd y_pi = pin::computeJointTorqueRegressor(model, data, s.q, s.v, s.a) * pi;
    out << (k ? ",\n" : "\n") << "{\"M\": [";
    for (int i = 0; i < nq; ++i) {
      out << (i ? ", " : "") << "[";
      for (int j = 0; j < nq; ++j) out << (j ? ", " : "") << M(i, j);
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
    out << "], \"Y_pi\": [";
    for (int i = 0; i < nq; ++i) out << (i ? ", " : "") << y_pi[i];
    out << "]}";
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
  report("crba", time_it(states, seconds, [&](const State & s) {
    pin::crba(model, data, s.q);
    fill_lower(data.M);
    return data.M(nq - 1, 0); }));
  report("crba_world", time_it(states, seconds, [&](const State & s) {
    pin::crba(model, data, s.q, pin::Convention::WORLD);
    fill_lower(data.M);
    return data.M(nq - 1, 0); }));
  report("nle", time_it(states, seconds, [&](const State & s) {
    return pin::nonLinearEffects(model, data, s.q, s.v)[0]; }));
  report("crba+nle", time_it(states, seconds, [&](const State & s) {
    pin::crba(model, data, s.q);
    fill_lower(data.M);
    return data.M(nq - 1, 0) + pin::nonLinearEffects(model, data, s.q, s.v)[0]; }));
  report("rnea", time_it(states, seconds, [&](const State & s) {
    return pin::rnea(model, data, s.q, s.v, s.a)[0]; }));
  // forward dynamics, with the default (LOCAL) and the WORLD convention, as crba
  report("aba", time_it(states, seconds, [&](const State & s) {
    return pin::aba(model, data, s.q, s.v, s.tau)[0]; }));
  report("aba_world", time_it(states, seconds, [&](const State & s) {
    return pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::WORLD)[0]; }));
  report("gravity", time_it(states, seconds, [&](const State & s) {
    return pin::computeGeneralizedGravity(model, data, s.q)[0]; }));
  // the joint torque regressor Y (nq x 10 nq, into data.jointTorqueRegressor)
  const int ny = 10 * (model.njoints - 1);
  report("regressor", time_it(states, seconds, [&](const State & s) {
    return pin::computeJointTorqueRegressor(model, data, s.q, s.v, s.a)(nq - 1, ny - 1); }));
  std::printf("\n  }\n}\n");
  return 0;
}
