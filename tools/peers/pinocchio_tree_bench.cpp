// Times Pinocchio's compiled C++ algorithms on a tree with a free-flyer base, for tools/bench_tree.py.
// The model is the one Pinocchio's Python URDF parser builds from the same URDF (the pip package
// ships no urdfdom headers for the C++ parser), written to stdin joint by joint: "njoints nframes
// samples", then per joint (after the free-flyer) "parent kind ax ay az <placement: R row-major, p>
// <inertia: m cx cy cz Ixx Ixy Ixz Iyy Iyz Izz>" with kind RX RY RZ PX PY PZ or RU/PU (unaligned axis),
// per tip frame "parent <placement>", then n rows "q (nq numbers) v (nv) a (nv)" so both sides time
// the same states. Prints "<algorithm> <ns per sample>" for rnea, crba, aba (and the FK, Jacobian and
// centroidal algorithms a whole-body controller calls), then "check_rnea <nv numbers>" of sample 0.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

using pinocchio::SE3;

static SE3 read_placement() {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) for (int j = 0; j < 3; ++j) std::cin >> R(i, j);
  std::cin >> p[0] >> p[1] >> p[2];
  return SE3(R, p);
}

int main() {
  int njoints = 0, nframes = 0, samples = 0;
  std::cin >> njoints >> nframes >> samples;
  pinocchio::Model model;
  model.addJoint(0, pinocchio::JointModelFreeFlyer(), SE3::Identity(), "root_joint");
  for (int k = 0; k < njoints; ++k) {
    int parent;
    std::string kind;
    Eigen::Vector3d axis;
    std::cin >> parent >> kind >> axis[0] >> axis[1] >> axis[2];
    const SE3 place = read_placement();
    const std::string name = "j" + std::to_string(k + 1);
    pinocchio::JointIndex id;
    if (kind == "RX") id = model.addJoint(parent, pinocchio::JointModelRX(), place, name);
    else if (kind == "RY") id = model.addJoint(parent, pinocchio::JointModelRY(), place, name);
    else if (kind == "RZ") id = model.addJoint(parent, pinocchio::JointModelRZ(), place, name);
    else if (kind == "PX") id = model.addJoint(parent, pinocchio::JointModelPX(), place, name);
    else if (kind == "PY") id = model.addJoint(parent, pinocchio::JointModelPY(), place, name);
    else if (kind == "PZ") id = model.addJoint(parent, pinocchio::JointModelPZ(), place, name);
    else if (kind == "RU") id = model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(axis), place, name);
    else id = model.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(axis), place, name);
    (void)id;
  }
  for (int k = 0; k <= njoints; ++k) {
    double m, cx, cy, cz, ixx, ixy, ixz, iyy, iyz, izz;
    std::cin >> m >> cx >> cy >> cz >> ixx >> ixy >> ixz >> iyy >> iyz >> izz;
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    model.inertias[k + 1] = pinocchio::Inertia(m, Eigen::Vector3d(cx, cy, cz), I);
  }
  for (int f = 0; f < nframes; ++f) {
    int parent;
    std::cin >> parent;
    const SE3 place = read_placement();
    model.addFrame(pinocchio::Frame("tip" + std::to_string(f), parent, place, pinocchio::OP_FRAME));
  }
  pinocchio::Data data(model);
  std::vector<Eigen::VectorXd> qs(samples, Eigen::VectorXd(model.nq)), vs(samples, Eigen::VectorXd(model.nv)),
      as(samples, Eigen::VectorXd(model.nv));
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < model.nq; ++i) std::cin >> qs[s][i];
    for (int i = 0; i < model.nv; ++i) std::cin >> vs[s][i];
    for (int i = 0; i < model.nv; ++i) std::cin >> as[s][i];
  }
  double sink = 0.0;
  auto time = [&](const char *name, auto &&f) {
    double best = 1e300;
    for (int r = 0; r < 50; ++r) {  // best of 50 passes over the samples
      auto t0 = std::chrono::steady_clock::now();
      for (int s = 0; s < samples; ++s) f(s);
      auto t1 = std::chrono::steady_clock::now();
      best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / samples);
    }
    std::cout << name << " " << best << "\n";
  };
  time("rnea", [&](int s) { sink += pinocchio::rnea(model, data, qs[s], vs[s], as[s])[0]; });
  time("crba", [&](int s) { sink += pinocchio::crba(model, data, qs[s])(0, 0); });
  time("aba", [&](int s) { sink += pinocchio::aba(model, data, qs[s], vs[s], as[s])[0]; });
  time("framesForwardKinematics", [&](int s) {
    pinocchio::framesForwardKinematics(model, data, qs[s]);
    sink += data.oMf.back().translation()[0];
  });
  time("computeJointJacobians", [&](int s) { sink += pinocchio::computeJointJacobians(model, data, qs[s])(0, 0); });
  time("ccrba", [&](int s) { sink += pinocchio::ccrba(model, data, qs[s], vs[s])(0, 0); });
  Eigen::VectorXd tau = pinocchio::rnea(model, data, qs[0], vs[0], as[0]);
  std::cout << std::setprecision(17) << "check_rnea";
  for (int i = 0; i < model.nv; ++i) std::cout << " " << tau[i];
  std::cout << "\nsink " << sink << "\n";
  return 0;
}
