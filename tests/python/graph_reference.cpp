// SPDX-License-Identifier: MIT
// The C++ side of tests/python/test_graph.py: reads a graph description (one factor or initial value
// a line), builds the graph with the C++ API, solves it with Levenberg-Marquardt and prints the
// estimates with full precision, so that the test compares them with the same graph built in Python.
//
// Lines (whitespace separated; ids are epoch indices, system the constellation index):
//   init  EPOCH SYSTEM x y z vx vy vz bias drift
//   pr    EPOCH SYSTEM rho sx sy sz sigma       (Huber 1.345)
//   dop   EPOCH SYSTEM rate sx sy sz svx svy svz sigma
//   cv    EPOCH0 EPOCH1 dt sigma                (isotropic)
//   smm   EPOCH0 EPOCH1 dt sigma
//   clk   EPOCH0 EPOCH1 SYSTEM dt sigma
//   drift EPOCH0 EPOCH1 sigma                   (between factor on ClockDrift)
// With REPEAT (graph_reference GRAPH.txt REPEAT) the graph is built and solved that many times and the
// last run reported, timed in a warm process. Output: `cost INITIAL FINAL ITERATIONS`, then `EPOCH x y z vx vy vz bias drift` per epoch; on stderr
// `timing build_s B solve_s S build_cpu_s ... solve_cpu_s ...` (building the graph from the parsed
// lines, and the LM solve: wall and CPU time).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <canyon/core/between_factor.hpp>
#include <canyon/factors/doppler_factor.hpp>
#include <canyon/factors/motion_factors.hpp>
#include <canyon/factors/pseudorange_factor.hpp>
#include <canyon/solvers/optimizer.hpp>

using namespace canyon;

namespace {

/// One line of the description, parsed (the graph is built from these after the whole file is read,
/// so that the build is timed apart from the parsing).
struct Line {
  std::string kind;
  std::uint64_t e = 0, e1 = 0;
  int sys = 0;
  std::vector<double> x;
};

std::vector<Line> parse(std::istream& in) {
  std::vector<Line> lines;
  std::string text;
  while (std::getline(in, text)) {
    std::istringstream s(text);
    Line l;
    s >> l.kind;
    if (l.kind.empty()) continue;
    if (l.kind == "init" || l.kind == "pr" || l.kind == "dop") s >> l.e >> l.sys;
    else if (l.kind == "clk") s >> l.e >> l.e1 >> l.sys;
    else s >> l.e >> l.e1;
    for (double v = 0; s >> v;) l.x.push_back(v);
    lines.push_back(std::move(l));
  }
  return lines;
}

Eigen::Vector3d vec3(const std::vector<double>& x, std::size_t i) { return {x[i], x[i + 1], x[i + 2]}; }
Eigen::Matrix<double, 1, 1> scalar(double v) { return Eigen::Matrix<double, 1, 1>(v); }

/// The initial values of the `init` lines, kind by kind (every position, then every velocity, clock
/// bias and drift): the layout Values.insert_many gives the Python graph, so that both graphs have the
/// same variable order and so the same elimination order.
void insert_initial_values(const std::vector<Line>& lines, Values& v) {
  for (int kind = 0; kind < 4; ++kind)
    for (const Line& l : lines) {
      if (l.kind != "init") continue;
      if (kind == 0) v.insert(position_key(l.e), vec3(l.x, 0));
      if (kind == 1) v.insert(velocity_key(l.e), vec3(l.x, 3));
      if (kind == 2) v.insert(clock_bias_key(l.e, l.sys), scalar(l.x[6]));
      if (kind == 3) v.insert(clock_drift_key(l.e), scalar(l.x[7]));
    }
}

/// Adds the factor of one line (nothing for an `init` line); false for an unknown kind.
bool add(const Line& l, FactorGraph& g) {
  const auto sys = static_cast<gnss::System>(l.sys);
  if (l.kind == "init") {
    return true;  // insert_initial_values
  } else if (l.kind == "pr") {
    g.add(PseudorangeFactor(position_key(l.e), clock_bias_key(l.e, l.sys), l.x[0], vec3(l.x, 1), sys, l.x[4],
                            RobustKernel::huber(1.345)));
  } else if (l.kind == "dop") {
    g.add(DopplerFactor(position_key(l.e), velocity_key(l.e), clock_drift_key(l.e), l.x[0], vec3(l.x, 1), vec3(l.x, 4),
                        sys, l.x[7]));
  } else if (l.kind == "cv") {
    g.add(ConstantVelocityFactor(position_key(l.e), position_key(l.e1), velocity_key(l.e), velocity_key(l.e1), l.x[0],
                                 NoiseModel<3>::isotropic(l.x[1])));
  } else if (l.kind == "smm") {
    g.add(SmoothnessFactor(velocity_key(l.e), velocity_key(l.e1), l.x[0], NoiseModel<3>::isotropic(l.x[1])));
  } else if (l.kind == "clk") {
    g.add(ClockBiasFactor(clock_bias_key(l.e, l.sys), clock_bias_key(l.e1, l.sys), clock_drift_key(l.e),
                          clock_drift_key(l.e1), l.x[0], l.x[1]));
  } else if (l.kind == "drift") {
    g.add(BetweenFactor<ClockDrift>(clock_drift_key(l.e), clock_drift_key(l.e1), scalar(0.0),
                                    NoiseModel<1>::isotropic(l.x[0])));
  } else {
    return false;
  }
  return true;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// CPU time of this process since `c` (the machine may be shared: wall time then includes waiting).
double cpu_seconds_since(std::clock_t c) { return static_cast<double>(std::clock() - c) / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s GRAPH.txt [REPEAT]\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  const std::vector<Line> lines = parse(in);
  const int repeat = argc == 3 ? std::max(1, std::atoi(argv[2])) : 1;
  FactorGraph g;
  Values v;
  OptimizerSummary sum;
  double build_s = 0, solve_s = 0, build_cpu_s = 0, solve_cpu_s = 0;
  for (int r = 0; r < repeat; ++r) {  // the last run is timed in a warm process (its memory touched before)
    const auto t_build = std::chrono::steady_clock::now();
    const std::clock_t c_build = std::clock();
    g = FactorGraph();
    v = Values();
    insert_initial_values(lines, v);
    for (const Line& l : lines)
      if (!add(l, g)) {
        std::fprintf(stderr, "%s: unknown line kind '%s'\n", argv[1], l.kind.c_str());
        return 1;
      }
    build_s = seconds_since(t_build);
    build_cpu_s = cpu_seconds_since(c_build);
    const auto t_solve = std::chrono::steady_clock::now();
    const std::clock_t c_solve = std::clock();
    sum = optimize_levenberg_marquardt(g, v);
    solve_s = seconds_since(t_solve);
    solve_cpu_s = cpu_seconds_since(c_solve);
  }
  std::printf("cost %.17g %.17g %zu\n", sum.initial_cost, sum.final_cost, sum.iterations.size());
  for (const Line& l : lines) {
    if (l.kind != "init") continue;
    const Eigen::Vector3d p = v.get(position_key(l.e)), vel = v.get(velocity_key(l.e));
    std::printf("%llu %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", static_cast<unsigned long long>(l.e), p.x(),
                p.y(), p.z(), vel.x(), vel.y(), vel.z(), v.get(clock_bias_key(l.e, l.sys))[0],
                v.get(clock_drift_key(l.e))[0]);
  }
  std::fprintf(stderr, "timing build_s %.6f solve_s %.6f build_cpu_s %.6f solve_cpu_s %.6f\n", build_s, solve_s,
               build_cpu_s, solve_cpu_s);
  return 0;
}
