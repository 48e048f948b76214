// Side-by-side timing of Pinocchio's C++ algorithms on the same URDF (loaded by Pinocchio), states and call pattern as
// examples/04_dynamics_timing.rs. Built and run by tests/pinocchio_timing.sh. Prints one line per
// algorithm: "<name> <median µs per call over rounds> <best round µs per call>".
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

using Clock = std::chrono::steady_clock;

template <typename F>
void bench(const char* name, int n_states, F f) {
  const int calls = 20000, rounds = 15;
  for (int i = 0; i < calls; ++i) f(i % n_states);  // warm-up
  std::vector<double> per_call;
  for (int r = 0; r < rounds; ++r) {
    auto t0 = Clock::now();
    for (int i = 0; i < calls; ++i) f(i % n_states);
    auto t1 = Clock::now();
    per_call.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / calls);
  }
  std::sort(per_call.begin(), per_call.end());
  std::printf("%s %.4f %.4f\n", name, per_call[rounds / 2], per_call[0]);
}

int main(int argc, char** argv) {
  // The model comes from Pinocchio's own URDF parser, serialized by tests/pinocchio_timing.sh
  // (the pip wheel ships no urdfdom headers for C++).
  if (argc < 3) { std::fprintf(stderr, "usage: %s MODEL_BINARY FRAME\n", argv[0]); return 2; }
  pinocchio::Model model;
  model.loadFromBinary(argv[1]);
  pinocchio::Data data(model);
  const auto fid = model.getFrameId(argv[2]);
  const int n = 64;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::VectorXd> qs, vs, as;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd q(model.nq), v(model.nv), a(model.nv);
    for (int i = 0; i < model.nq; ++i) {
      double lo = std::max(model.lowerPositionLimit[i], -3.0), hi = std::min(model.upperPositionLimit[i], 3.0);
      q[i] = lo + (hi - lo) * u(rng);
    }
    for (int i = 0; i < model.nv; ++i) { v[i] = -2.0 + 4.0 * u(rng); a[i] = -5.0 + 10.0 * u(rng); }
    qs.push_back(q); vs.push_back(v); as.push_back(a);
  }
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv);
  pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, model.nv);
  volatile double sink = 0;
  bench("forward_kinematics", n, [&](int k) {
    pinocchio::forwardKinematics(model, data, qs[k]);
    sink = sink + pinocchio::updateFramePlacement(model, data, fid).translation()[0];
  });
  bench("frame_jacobian", n, [&](int k) {
    pinocchio::computeFrameJacobian(model, data, qs[k], fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
    sink = sink + J(0, 0);
  });
  bench("jdot_qdot", n, [&](int k) {
    pinocchio::forwardKinematics(model, data, qs[k], vs[k], zero);
    sink = sink + pinocchio::getFrameClassicalAcceleration(model, data, fid, pinocchio::LOCAL_WORLD_ALIGNED).linear()[0];
  });
  bench("rnea", n, [&](int k) { sink = sink + pinocchio::rnea(model, data, qs[k], vs[k], as[k])[0]; });
  bench("nonlinear_effects", n, [&](int k) { sink = sink + pinocchio::nonLinearEffects(model, data, qs[k], vs[k])[0]; });
  bench("generalized_gravity", n, [&](int k) { sink = sink + pinocchio::computeGeneralizedGravity(model, data, qs[k])[0]; });
  bench("crba", n, [&](int k) { sink = sink + pinocchio::crba(model, data, qs[k], pinocchio::Convention::WORLD)(0, 0); });
  bench("aba", n, [&](int k) { sink = sink + pinocchio::aba(model, data, qs[k], vs[k], as[k], pinocchio::Convention::WORLD)[0]; });
  // The controller's per-cycle update: FK with v (a = 0), M, h, frame J (LWA) and J̇q̇.
  bench("whole_update", n, [&](int k) {
    pinocchio::forwardKinematics(model, data, qs[k], vs[k], zero);
    pinocchio::crba(model, data, qs[k], pinocchio::Convention::WORLD);
    pinocchio::nonLinearEffects(model, data, qs[k], vs[k]);
    pinocchio::computeFrameJacobian(model, data, qs[k], fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
    sink = sink + pinocchio::getFrameClassicalAcceleration(model, data, fid, pinocchio::LOCAL_WORLD_ALIGNED).linear()[0] + data.M(0, 0) + data.nle[0];
  });
  return 0;
}
