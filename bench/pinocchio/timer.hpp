// Shared by timing.cpp and timing_casadi.cpp: the states (states.txt, written by prepare.py:
// q, v, a and the torque tau = M a + H of dynsimp's exact model, nq numbers each, one state a
// line) and ns per call of a function over all of them.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

struct State { Eigen::VectorXd q, v, a, tau; };

static std::vector<State> read_states(const std::string & path, int nq) {
  std::ifstream in(path);
  if (!in) { std::fprintf(stderr, "bench: cannot read %s\n", path.c_str()); std::exit(2); }
  std::vector<State> states;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    State s{Eigen::VectorXd(nq), Eigen::VectorXd(nq), Eigen::VectorXd(nq), Eigen::VectorXd(nq)};
    for (int i = 0; i < nq; ++i) ls >> s.q[i];
    for (int i = 0; i < nq; ++i) ls >> s.v[i];
    for (int i = 0; i < nq; ++i) ls >> s.a[i];
    for (int i = 0; i < nq; ++i) ls >> s.tau[i];
    if (!ls) { std::fprintf(stderr, "bench: %s: bad state line\n", path.c_str()); std::exit(2); }
    states.push_back(s);
  }
  return states;
}


static volatile double g_sink; // keeps the results alive

// ns per call: several rounds, each a pass (repeated) over all states; median of the rounds.
struct Timing { double median_ns, min_ns; long calls; };

template <class F>
static Timing time_it(const std::vector<State> & states, double seconds, F && f) {
  using clock = std::chrono::steady_clock;
  double acc = 0;
  // Warm-up and calibration: how many passes fill about 20 ms.
  auto t0 = clock::now();
  long passes = 0;
  while (std::chrono::duration<double>(clock::now() - t0).count() < 0.2) {
    for (const auto & s : states) acc += f(s);
    ++passes;
  }
  const double pass_s = 0.2 / passes;
  const long per_round = std::max<long>(1, (long)(0.02 / pass_s));
  const int rounds = std::max(5, (int)(seconds / 0.02));
  std::vector<double> ns;
  for (int r = 0; r < rounds; ++r) {
    auto a = clock::now();
    for (long p = 0; p < per_round; ++p)
      for (const auto & s : states) acc += f(s);
    auto b = clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(b - a).count() / (per_round * (double)states.size()));
  }
  g_sink = acc;
  std::sort(ns.begin(), ns.end());
  return {ns[ns.size() / 2], ns.front(), (long)rounds * per_round * (long)states.size()};
}

