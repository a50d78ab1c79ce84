// Pinocchio C++ timings of the operations opspace implements, for the side-by-side
// comparison driven by benchmarks/run_all.py (which builds this file with build.sh).
//
//   bench URDF [--free-flyer] [--frame NAME] [--inputs FILE] [--budget SECONDS] [--name NAME]
//         [--only OP,OP] [--iters N]
//
// Loads the URDF (with a free-flyer root joint if asked), reads fixed states from FILE
// (written by run_all.py in Pinocchio's layout: a line "N nq nv", then N lines of
// q (nq) v (nv) a (nv) tau (nv)) or, without FILE, makes 64 states itself (seeded), and
// times each operation over those states, cycling through them. Prints one JSON object:
// per operation the median, minimum and spread of the per-call time in nanoseconds over
// the samples taken within the time budget. With --iters N each operation is instead run
// N times untimed inside bench_run_iters (for valgrind --tool=callgrind instruction counts).
//
// Operations (same work as the opspace rows they are compared with):
//   fk        forwardKinematics(q): placements of every joint
//   fk_jac    computeFrameJacobian(q, frame, LOCAL_WORLD_ALIGNED): its own forward pass over
//             the frame's support, then the 6 x nv Jacobian of the frame origin in world axes
//   rnea      rnea(q, v, a)
//   crba      crba(q, WORLD) then the strictly lower triangle copied from the upper one
//             (opspace returns A full and symmetric)
//   aba       aba(q, v, tau, WORLD)
//   gravity   computeGeneralizedGravity(q)
//   lambda    the operational-space inertia of the frame by the route of issue 5:
//             computeMinverse(q), computeFrameJacobian(q, frame, LOCAL_WORLD_ALIGNED),
//             A^-1 symmetrised, J A^-1 J^T, its Cholesky factor and Lambda = (J A^-1 J^T)^-1
//             from that factor.
// Conventions (LOCAL vs WORLD) for crba and aba: both are timed (crba_local, aba_local) and
// the faster is reported under the plain name, so Pinocchio is given its best.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace pin = pinocchio;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// The shipped library's explicit instantiations take Eigen::Ref<const VectorXd> arguments;
// in the template-instantiation build pass exactly that type so the calls resolve to the
// library's code (what `import pinocchio` runs) rather than to a local instantiation.
#ifdef PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
using Arg = Eigen::Ref<const VectorXd>;
#else
using Arg = const VectorXd &;
#endif

// Keeps the compiler from discarding a result (same idea as Google Benchmark's DoNotOptimize).
template <class T>
inline void keep(T const &value) {
  asm volatile("" : : "r,m"(value) : "memory");
}
inline void clobber() { asm volatile("" : : : "memory"); }

struct Stats {
  double median_ns, min_ns, p25_ns, p75_ns;
  size_t samples, iters_per_sample;
};

// Runs `f(k)` (k = state index) in samples of `iters` calls each, for about `budget` seconds
// after a short warm-up; `iters` is set so a sample lasts about 0.5 ms.
static Stats measure(const std::function<void(size_t)> &f, size_t nstates, double budget) {
  using clk = std::chrono::steady_clock;
  auto run = [&](size_t iters, size_t &k) {
    auto t0 = clk::now();
    for (size_t i = 0; i < iters; ++i) {
      f(k);
      k = (k + 1 == nstates) ? 0 : k + 1;
    }
    clobber();
    return std::chrono::duration<double, std::nano>(clk::now() - t0).count();
  };
  size_t k = 0;
  // warm-up and calibration
  size_t iters = 1;
  double t = 0;
  while ((t = run(iters, k)) < 2e5) iters *= 2;
  iters = std::max<size_t>(1, (size_t)(iters * 5e5 / t));
  std::vector<double> per_call;
  auto start = clk::now();
  while (std::chrono::duration<double>(clk::now() - start).count() < budget || per_call.size() < 5) {
    per_call.push_back(run(iters, k) / iters);
  }
  std::sort(per_call.begin(), per_call.end());
  auto q = [&](double p) { return per_call[(size_t)(p * (per_call.size() - 1) + 0.5)]; };
  return Stats{q(0.5), per_call.front(), q(0.25), q(0.75), per_call.size(), iters};
}

// Runs `f` n times on states 0, 1, ... (cycling). Not inlined, so that
// `valgrind --tool=callgrind --toggle-collect='*bench_run_iters*'` counts exactly these calls.
__attribute__((noinline)) void bench_run_iters(const std::function<void(size_t)> &f, size_t nstates, size_t n) {
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    f(k);
    k = (k + 1 == nstates) ? 0 : k + 1;
  }
  clobber();
}

static void usage() {
  std::cerr << "usage: bench URDF [--free-flyer] [--frame NAME] [--inputs FILE] [--budget SECONDS] [--name NAME]"
               " [--only OP,OP] [--iters N]\n";
  std::exit(2);
}

int main(int argc, char **argv) {
  if (argc < 2) usage();
  std::string urdf = argv[1], frame_name, inputs, name = "robot", only;
  bool free_flyer = false;
  double budget = 0.2;
  long iters = 0;  // > 0: run each operation this many times, untimed (for instruction counts)
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    if (a == "--free-flyer") free_flyer = true;
    else if (a == "--frame") frame_name = next();
    else if (a == "--inputs") inputs = next();
    else if (a == "--budget") budget = std::atof(next().c_str());
    else if (a == "--name") name = next();
    else if (a == "--only") only = next();
    else if (a == "--iters") iters = std::atol(next().c_str());
    else usage();
  }

  pin::Model model;
  if (free_flyer) pin::urdf::buildModel(urdf, pin::JointModelFreeFlyer(), model);
  else pin::urdf::buildModel(urdf, model);
  pin::Data data(model);
  const int nq = model.nq, nv = model.nv;

  pin::FrameIndex fid = model.frames.size() - 1;
  if (!frame_name.empty()) {
    if (!model.existFrame(frame_name)) {
      std::cerr << "unknown frame " << frame_name << "\n";
      return 2;
    }
    fid = model.getFrameId(frame_name);
  }

  // fixed states
  std::vector<VectorXd> Q, V, A, T;
  if (!inputs.empty()) {
    std::ifstream in(inputs);
    size_t n;
    int fnq, fnv;
    if (!(in >> n >> fnq >> fnv) || fnq != nq || fnv != nv) {
      std::cerr << "inputs file " << inputs << ": header does not match nq = " << nq << ", nv = " << nv << "\n";
      return 2;
    }
    for (size_t s = 0; s < n; ++s) {
      VectorXd q(nq), v(nv), a(nv), t(nv);
      for (int i = 0; i < nq; ++i) in >> q[i];
      for (int i = 0; i < nv; ++i) in >> v[i];
      for (int i = 0; i < nv; ++i) in >> a[i];
      for (int i = 0; i < nv; ++i) in >> t[i];
      if (!in) {
        std::cerr << "inputs file " << inputs << ": too short\n";
        return 2;
      }
      Q.push_back(q);
      V.push_back(v);
      A.push_back(a);
      T.push_back(t);
    }
  } else {
    std::mt19937_64 rng(0);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (size_t s = 0; s < 64; ++s) {
      VectorXd dq(nv), v(nv), a(nv), t(nv);
      for (int i = 0; i < nv; ++i) dq[i] = u(rng), v[i] = u(rng), a[i] = u(rng), t[i] = u(rng);
      Q.push_back(pin::integrate(model, pin::neutral(model), dq));
      V.push_back(v);
      A.push_back(a);
      T.push_back(t);
    }
  }
  const size_t ns = Q.size();

  pin::Data::Matrix6x J = pin::Data::Matrix6x::Zero(6, nv);
  MatrixXd Minv(nv, nv), JMinv(6, nv), L6(6, 6), Lambda(6, 6);
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt;
  Eigen::Matrix<double, 6, 6> K;

  std::vector<std::pair<std::string, std::function<void(size_t)>>> ops = {
      {"fk", [&](size_t k) { pin::forwardKinematics(model, data, Arg(Q[k])); keep(data.oMi.back()); }},
      {"fk_jac",
       [&](size_t k) {
         pin::computeFrameJacobian(model, data, Q[k], fid, pin::LOCAL_WORLD_ALIGNED, J);
         keep(J(0, 0));
       }},
      {"rnea", [&](size_t k) { keep(pin::rnea(model, data, Arg(Q[k]), Arg(V[k]), Arg(A[k]))[0]); }},
      {"crba_local",
       [&](size_t k) {
         pin::crba(model, data, Arg(Q[k]), pin::Convention::LOCAL);
         data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
         keep(data.M(nv - 1, 0));
       }},
      {"crba",
       [&](size_t k) {
         pin::crba(model, data, Arg(Q[k]), pin::Convention::WORLD);
         data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
         keep(data.M(nv - 1, 0));
       }},
      {"aba_local", [&](size_t k) { keep(pin::aba(model, data, Arg(Q[k]), Arg(V[k]), Arg(T[k]), pin::Convention::LOCAL)[0]); }},
      {"aba", [&](size_t k) { keep(pin::aba(model, data, Arg(Q[k]), Arg(V[k]), Arg(T[k]), pin::Convention::WORLD)[0]); }},
      {"gravity", [&](size_t k) { keep(pin::computeGeneralizedGravity(model, data, Arg(Q[k]))[0]); }},
      {"lambda",
       [&](size_t k) {
         pin::computeMinverse(model, data, Arg(Q[k]));
         pin::computeFrameJacobian(model, data, Q[k], fid, pin::LOCAL_WORLD_ALIGNED, J);
         data.Minv.triangularView<Eigen::StrictlyLower>() = data.Minv.transpose().triangularView<Eigen::StrictlyLower>();
         JMinv.noalias() = J * data.Minv;
         K.noalias() = JMinv * J.transpose();
         llt.compute(K);
         Lambda.setIdentity();
         llt.solveInPlace(Lambda);
         keep(Lambda(5, 5));
       }},
  };

  // Check once that the dynamics agree with each other (guards against a broken build).
  {
    pin::crba(model, data, Q[0], pin::Convention::WORLD);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    MatrixXd M = data.M;
    VectorXd b = pin::rnea(model, data, Q[0], V[0], VectorXd::Zero(nv));
    VectorXd ddq = pin::aba(model, data, Q[0], V[0], T[0], pin::Convention::WORLD);
    double err = (M * ddq + b - T[0]).norm();
    if (!(err < 1e-8 * (1 + T[0].norm()))) {
      std::cerr << "self-check failed: |M aba + b - tau| = " << err << "\n";
      return 1;
    }
  }

  std::ostringstream js;
  js.precision(6);
  js << "{\"impl\": \"pinocchio-cpp\", \"pinocchio_version\": \"" << PINOCCHIO_VERSION << "\", \"eigen_version\": \""
     << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << "\", \"template_instantiation\": "
#ifdef PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
     << "true"
#else
     << "false"
#endif
     << ", \"name\": \"" << name << "\", \"nq\": " << nq << ", \"nv\": " << nv << ", \"frame\": \""
     << model.frames[fid].name << "\", \"states\": " << ns << ", \"results\": {";
  bool first = true;
  for (auto &op : ops) {
    if (!only.empty() && ("," + only + ",").find("," + op.first + ",") == std::string::npos) continue;
    if (iters > 0) {
      bench_run_iters(op.second, ns, (size_t)iters);
      js << (first ? "" : ", ") << "\"" << op.first << "\": {\"iters\": " << iters << "}";
      first = false;
      continue;
    }
    Stats s = measure(op.second, ns, budget);
    js << (first ? "" : ", ") << "\"" << op.first << "\": {\"median_ns\": " << s.median_ns << ", \"min_ns\": " << s.min_ns
       << ", \"p25_ns\": " << s.p25_ns << ", \"p75_ns\": " << s.p75_ns << ", \"samples\": " << s.samples
       << ", \"iters_per_sample\": " << s.iters_per_sample << "}";
    first = false;
  }
  js << "}}";
  std::cout << js.str() << std::endl;
  return 0;
}
