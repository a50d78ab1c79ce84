// Pinocchio C++ side of the operational-space benchmark: Λ of a 6-D frame task
// by Pinocchio's route (computeMinverse + frame Jacobian + J A⁻¹ Jᵀ + Cholesky),
// timed as the best of 200 batches of 2000 calls (the least disturbed batch on a
// shared machine), on example-robot-data's Panda reduced to its 7 arm joints.
// Built and run, next to opspace's route timed the same way, by
// benchmarks/bench_opspace_rust.sh.
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/frames.hpp>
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
int main(int argc, char** argv) {
  Model full; pinocchio::urdf::buildModel(argv[1], full);
  std::vector<JointIndex> lock = {8, 9};
  Model model = buildReducedModel(full, lock, neutral(full));
  Data data(model);
  FrameIndex fid = model.getFrameId("panda_link8");
  Eigen::VectorXd q = randomConfiguration(model);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, model.nv), Lam(6, 6);
  Eigen::LLT<Eigen::MatrixXd> llt(6);
  Eigen::MatrixXd I6 = Eigen::MatrixXd::Identity(6, 6);
  double lam = minbatch([&] {
    computeMinverse(model, data, q);
    data.Minv.triangularView<Eigen::StrictlyLower>() = data.Minv.transpose().triangularView<Eigen::StrictlyLower>();
    computeFrameJacobian(model, data, q, fid, LOCAL_WORLD_ALIGNED, J);
    Eigen::MatrixXd Linv = J * data.Minv * J.transpose();
    llt.compute(Linv);
    Lam = llt.solve(I6);
  });
  std::cout << "panda-7dof nv=" << model.nv << " Lambda (computeMinverse + J + J Minv J^T + LLT) " << lam << " ns" << std::endl;
}
