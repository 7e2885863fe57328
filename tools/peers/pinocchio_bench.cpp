// Times Pinocchio's compiled C++ algorithms on a serial arm given as joints about z of link frames
// (kinegen.model.export.joint_frames, the frames of the robot's URDF), for tools/bench.py. Reads
// from stdin: "n_joints n_samples", one row per joint "type r00 r01 r02 r10 r11 r12 r20 r21 r22
// px py pz" (type 0 revolute, 1 prismatic; the placement from the previous link frame), one row
// "m cx cy cz Ixx Iyy Izz Ixy Ixz Iyz" per link (its frame, inertia about the COM), the tool
// placement (12 numbers) and the gravity vector. Prints "<name> <ns per sample>" per algorithm
// (kinematics, rnea, crba, aba, the RNEA / ABA derivatives and the joint-torque regressor),
// then cross-checks at q = 0.1..0.6: "pose <16 numbers>" and "rnea_check <n numbers>".
#include <chrono>
#include <iomanip>
#include <iostream>
#include <random>
#include <vector>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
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
  int n = 0, samples = 0;
  std::cin >> n >> samples;
  std::vector<int> type(n);
  std::vector<SE3> place;
  for (int k = 0; k < n; ++k) {
    std::cin >> type[k];
    place.push_back(read_placement());
  }
  std::vector<pinocchio::Inertia> inertia;
  for (int k = 0; k < n; ++k) {
    double m, cx, cy, cz, ixx, iyy, izz, ixy, ixz, iyz;
    std::cin >> m >> cx >> cy >> cz >> ixx >> iyy >> izz >> ixy >> ixz >> iyz;
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    inertia.emplace_back(m, Eigen::Vector3d(cx, cy, cz), I);
  }
  SE3 placement = read_placement();  // the tool
  double gx, gy, gz;
  std::cin >> gx >> gy >> gz;
  pinocchio::Model model;
  pinocchio::JointIndex parent = 0;
  for (int k = 0; k < n; ++k) {
    const std::string name = "j" + std::to_string(k + 1);
    parent = type[k] == 0 ? model.addJoint(parent, pinocchio::JointModelRZ(), place[k], name)
                          : model.addJoint(parent, pinocchio::JointModelPZ(), place[k], name);
    model.appendBodyToJoint(parent, inertia[k], SE3::Identity());
  }
  model.gravity.linear(Eigen::Vector3d(gx, gy, gz));
  pinocchio::Data data(model);
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> uni(-3.14, 3.14);
  std::vector<Eigen::VectorXd> qs(samples, Eigen::VectorXd(n));
  for (auto &q : qs) for (int k = 0; k < n; ++k) q[k] = uni(gen);
  double sink = 0.0;
  auto time = [&](const char *name, auto &&f) {
    double best = 1e300;
    for (int r = 0; r < 7; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      for (const auto &q : qs) { f(q); sink += data.oMi[n].translation()[0]; }
      auto t1 = std::chrono::steady_clock::now();
      best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / samples);
    }
    std::cout << name << " " << best << "\n";
  };
  time("forwardKinematics", [&](const Eigen::VectorXd &q) { pinocchio::forwardKinematics(model, data, q); });
  time("computeJointJacobians", [&](const Eigen::VectorXd &q) { pinocchio::computeJointJacobians(model, data, q); });
  Eigen::VectorXd v = Eigen::VectorXd::Constant(n, 0.2), acc = Eigen::VectorXd::Constant(n, 0.3);
  time("rnea", [&](const Eigen::VectorXd &q) { pinocchio::rnea(model, data, q, v, acc); });
  time("crba", [&](const Eigen::VectorXd &q) { pinocchio::crba(model, data, q); });
  time("aba", [&](const Eigen::VectorXd &q) { pinocchio::aba(model, data, q, v, acc); });
  // Carpentier & Mansard 2018: dtau/dq, dtau/dv (and M) in data; ddq/dq, ddq/dv, Minv in data
  time("computeRNEADerivatives", [&](const Eigen::VectorXd &q) {
    pinocchio::computeRNEADerivatives(model, data, q, v, acc);
    sink += data.dtau_dq(n - 1, 0);
  });
  time("computeABADerivatives", [&](const Eigen::VectorXd &q) {
    pinocchio::computeABADerivatives(model, data, q, v, acc);
    sink += data.ddq_dq(n - 1, 0);
  });
  // tau = Y(q, v, a) pi, Pinocchio's 10 parameters per joint (m, m c, inertia about the joint origin)
  time("computeJointTorqueRegressor", [&](const Eigen::VectorXd &q) {
    pinocchio::computeJointTorqueRegressor(model, data, q, v, acc);
    sink += data.jointTorqueRegressor(n - 1, 0);
  });
  Eigen::VectorXd q(n);
  for (int k = 0; k < n; ++k) q[k] = 0.1 + 0.5 * k / std::max(1, n - 1);
  pinocchio::forwardKinematics(model, data, q);
  SE3 tool = data.oMi[n] * placement;
  Eigen::Matrix4d T = tool.toHomogeneousMatrix();
  std::cout << std::setprecision(17) << "pose";
  for (int i = 0; i < 4; ++i) for (int j = 0; j < 4; ++j) std::cout << " " << T(i, j);
  std::cout << "\nrnea_check";
  Eigen::VectorXd tau = pinocchio::rnea(model, data, q, v, acc);
  for (int k = 0; k < n; ++k) std::cout << " " << tau[k];
  std::cout << "\n" << "sink " << sink << "\n";
  return 0;
}
