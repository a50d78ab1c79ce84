// Pinocchio C++ side of the dynamics benchmark: FK, RNEA, CRBA (world
// convention), ABA and g on URDFs, timed as the best of 200 batches of 2000 calls
// (the least disturbed batch on a shared machine). Built and run, next to the
// opspace numbers measured the same way, by benchmarks/bench_dynamics_rust.sh.
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <chrono>
#include <iostream>
using namespace pinocchio;
template <class F> double minbatch(F f) {
  const int n = 2000; double best = 1e9;
  for (int r = 0; r < 200; ++r) {
    auto t = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) f();
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count() / n;
    best = std::min(best, dt);
  }
  return best * 1e9;
}
void run(const char* name, const Model& model) {
  Data data(model);
  Eigen::VectorXd q = randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq));
  if (model.joints[1].nq() == 7) q.segment<4>(3).normalize();
  Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv), a = Eigen::VectorXd::Random(model.nv);
  double fk = minbatch([&]{ forwardKinematics(model, data, q); });
  double r = minbatch([&]{ rnea(model, data, q, v, a); });
  double c = minbatch([&]{ crba(model, data, q, Convention::WORLD); });
  double ab = minbatch([&]{ aba(model, data, q, v, a, Convention::WORLD); });
  double g = minbatch([&]{ computeGeneralizedGravity(model, data, q); });
  std::cout << name << " nv=" << model.nv << " fk " << fk << " rnea " << r << " crba " << c << " aba " << ab << " gravity " << g << " ns" << std::endl;
}
int main(int argc, char** argv) {
  for (int k = 1; k < argc; k += 2) {
    Model model; std::string which = argv[k + 1];
    if (which == "free") pinocchio::urdf::buildModel(argv[k], JointModelFreeFlyer(), model); else pinocchio::urdf::buildModel(argv[k], model);
    run(argv[k], model);
    if (model.nv == 9 && which != "free") {
      std::vector<JointIndex> lock = {8, 9};
      Model red = buildReducedModel(model, lock, neutral(model));
      run("panda-7dof", red);
    }
  }
}
