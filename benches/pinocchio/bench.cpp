// Pinocchio reference timings for the side-by-side comparison with `mm-sim bench`.
//
//   bench MODEL.txt [--ee LINK] [--n N] [--model NAME] [--gravity GX,GY,GZ]
//
// MODEL.txt is a Pinocchio model saved with `Model.saveToText` (run.sh makes it from a
// URDF with Python's buildModelFromUrdf: fixed root, fixed joints merged). Loading it
// here, rather than calling the prebuilt URDF parser library, keeps every Eigen object
// inside this translation unit: the library is built without -march=native, and mixing
// the two alignments crashes. The program then times each algorithm on N (default 100000) random states after a warm-up:
// the states are drawn once, the calls are timed in chunks of 100 consecutive calls on
// different states (so the clock's own cost is < 1 %), and the median over chunks of the
// per-call time is reported in ns. Prints one JSON object with the keys of `mm-sim bench`
// (docs/inspect.md): model, nv, fk_ns, jacobian_ns, rnea_ns, crba_ns, aba_ns,
// rnea_derivatives_ns, aba_derivatives_ns, control_step_ns (always null here), plus "library".
//
//   fk_ns        forwardKinematics(model, data, q)          (placements of all joints)
//   jacobian_ns  computeFrameJacobian(model, data, q, ee, LOCAL_WORLD_ALIGNED, J)
//   rnea_ns      rnea(model, data, q, v, a)
//   crba_ns      crba(model, data, q)                       (upper triangle, as Pinocchio fills it)
//   aba_ns       aba(model, data, q, v, tau)
//   rnea_derivatives_ns  computeRNEADerivatives(model, data, q, v, a)  (dtau_dq, dtau_dv, M)
//   aba_derivatives_ns   computeABADerivatives(model, data, q, v, tau) (ddq_dq, ddq_dv, Minv)
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace pin = pinocchio;

static constexpr std::size_t kChunk = 100;

template <class F>
double median_ns(std::size_t n, F&& call) {
  // Warm-up: one pass over min(n, 1000) states.
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 1000); ++i) call(i);
  std::vector<double> per_call;
  per_call.reserve(n / kChunk + 1);
  for (std::size_t start = 0; start + kChunk <= n; start += kChunk) {
    auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = start; i < start + kChunk; ++i) call(i);
    auto t1 = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kChunk);
  }
  std::nth_element(per_call.begin(), per_call.begin() + per_call.size() / 2, per_call.end());
  return per_call[per_call.size() / 2];
}

int main(int argc, char** argv) {
  std::string file, ee, name;
  std::size_t n = 100000;
  Eigen::Vector3d gravity(0, 0, -9.81);
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "bench: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--ee") ee = value();
    else if (a == "--n") n = std::stoul(value());
    else if (a == "--model") name = value();
    else if (a == "--gravity") {
      std::stringstream ss(value());
      char c;
      ss >> gravity[0] >> c >> gravity[1] >> c >> gravity[2];
    } else if (file.empty()) file = a;
    else {
      std::cerr << "bench: unexpected argument " << a << "\n";
      return 2;
    }
  }
  if (file.empty() || n < kChunk) {
    std::cerr << "usage: bench MODEL.txt [--ee LINK] [--n N>=100] [--model NAME] [--gravity GX,GY,GZ]\n";
    return 2;
  }
  if (name.empty()) name = file;

  pin::Model model;
  model.loadFromText(file);
  model.gravity.linear(gravity);
  pin::Data data(model);
  if (ee.empty()) ee = model.frames.back().name;  // the last body of the tree
  if (!model.existFrame(ee, pin::BODY)) {
    std::cerr << "bench: --ee " << ee << ": no such link\n";
    return 2;
  }
  const pin::FrameIndex fid = model.getFrameId(ee, pin::BODY);

  // Random states: angles and positions uniform in [-pi, pi] (continuous joints as
  // (cos, sin)), velocities, accelerations and torques uniform in [-1, 1].
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), unit(-1.0, 1.0);
  std::vector<Eigen::VectorXd> qs(n), vs(n), as(n), taus(n);
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::VectorXd q = pin::neutral(model);
    for (pin::JointIndex j = 1; j < (pin::JointIndex)model.njoints; ++j) {
      const auto& jm = model.joints[j];
      if (jm.nq() == 2 && jm.nv() == 1) {
        double t = ang(rng);
        q[jm.idx_q()] = std::cos(t);
        q[jm.idx_q() + 1] = std::sin(t);
      } else {
        for (int r = 0; r < jm.nq(); ++r) q[jm.idx_q() + r] = ang(rng);
      }
    }
    qs[k] = q;
    vs[k] = Eigen::VectorXd::NullaryExpr(model.nv, [&]() { return unit(rng); });
    as[k] = Eigen::VectorXd::NullaryExpr(model.nv, [&]() { return unit(rng); });
    taus[k] = Eigen::VectorXd::NullaryExpr(model.nv, [&]() { return unit(rng); });
  }
  pin::Data::Matrix6x J(6, model.nv);
  J.setZero();
  double sink = 0;

  const double fk = median_ns(n, [&](std::size_t i) {
    pin::forwardKinematics(model, data, qs[i]);
    sink += data.oMi[model.njoints - 1].translation()[0];
  });
  const double jac = median_ns(n, [&](std::size_t i) {
    pin::computeFrameJacobian(model, data, qs[i], fid, pin::LOCAL_WORLD_ALIGNED, J);
    sink += J(0, 0);
  });
  const double rnea = median_ns(n, [&](std::size_t i) {
    sink += pin::rnea(model, data, qs[i], vs[i], as[i])[0];
  });
  const double crba = median_ns(n, [&](std::size_t i) {
    sink += pin::crba(model, data, qs[i])(0, 0);
  });
  const double aba = median_ns(n, [&](std::size_t i) {
    sink += pin::aba(model, data, qs[i], vs[i], taus[i])[0];
  });
  const double rnea_d = median_ns(n, [&](std::size_t i) {
    pin::computeRNEADerivatives(model, data, qs[i], vs[i], as[i]);
    sink += data.dtau_dq(0, 0);
  });
  const double aba_d = median_ns(n, [&](std::size_t i) {
    pin::computeABADerivatives(model, data, qs[i], vs[i], taus[i]);
    sink += data.ddq_dq(0, 0);
  });
  if (sink == 0.123456789) std::cerr << "";  // keep the results alive

  std::printf(
      "{\"model\":\"%s\",\"nv\":%d,\"fk_ns\":%.1f,\"jacobian_ns\":%.1f,\"rnea_ns\":%.1f,"
      "\"crba_ns\":%.1f,\"aba_ns\":%.1f,\"rnea_derivatives_ns\":%.1f,\"aba_derivatives_ns\":%.1f,"
      "\"control_step_ns\":null,\"library\":\"pinocchio %d.%d.%d\"}\n",
      name.c_str(), model.nv, fk, jac, rnea, crba, aba, rnea_d, aba_d, PINOCCHIO_MAJOR_VERSION,
      PINOCCHIO_MINOR_VERSION, PINOCCHIO_PATCH_VERSION);
  return 0;
}
