// pin_arm.hpp: what pin_bench.cpp (plain Pinocchio) and pin_cg_bench.cpp (Pinocchio's
// CppADCodeGen code generation) share, so that both build the same pinocchio::Model from
// convert.py's numeric model description and time the same states the same way.
//
// Include it after any header that must come first (pin_cg_bench.cpp includes
// pinocchio/codegen/cppadcg.hpp before it, as Pinocchio requires).
//
// Kinematics (one frame per link, as robot-sim derives them):
//   standard DH  T(i-1,i) = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)      (revolute)
//                T(i-1,i) = Rz(theta_i) Tz(d_i + q_i) Tx(a_i) Rx(alpha_i)      (prismatic)
//   modified DH  T(i-1,i) = Rx(alpha_i) Tx(a_i) Rz(theta_i + q_i) Tz(d_i)      (revolute)
//                T(i-1,i) = Rx(alpha_i) Tx(a_i) Rz(theta_i) Tz(d_i + q_i)      (prismatic)
// Link i's mass, centre of mass and inertia about the COM are given in frame i, the frame
// after joint i's whole transform. In Pinocchio each joint moves about (or along) the z axis
// of its own joint frame, so:
//   standard:  placement of joint i in joint i-1's frame = Tx(a_{i-1}) Rx(alpha_{i-1})
//              Rz(theta_i) Tz(d_i) (for a revolute joint Tz(d) commutes with its motion
//              Rz(q); a prismatic joint's motion Tz(q) follows Tz(d)); for joint 1 the
//              Tx Rx part is the identity; body i sits at Tx(a_i) Rx(alpha_i) in joint i's
//              frame;
//   modified:  placement = Rx(alpha_i) Tx(a_i) Rz(theta_i) Tz(d_i); body i at the identity.
// Gravity: model.gravity.linear() = the file's gravity vector (the acceleration of gravity
// in the base frame, the same convention as robot-sim's).
//

#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pinocchio/multibody.hpp"

using pinocchio::SE3;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

struct JointRow
{
  bool prismatic;
  double a, alpha, d, theta, mass;
  Vector3d com;
  Eigen::Matrix3d inertia;
  double viscous, coulomb;
};

struct Arm
{
  std::string name;
  bool modified = false;
  Vector3d gravity = Vector3d::Zero();
  std::vector<JointRow> joints;
  pinocchio::Model model;
  VectorXd viscous, coulomb;
};

static SE3 rotx(double t)
{
  return SE3(Eigen::AngleAxisd(t, Vector3d::UnitX()).toRotationMatrix(), Vector3d::Zero());
}
static SE3 rotz(double t)
{
  return SE3(Eigen::AngleAxisd(t, Vector3d::UnitZ()).toRotationMatrix(), Vector3d::Zero());
}
static SE3 transx(double x)
{
  return SE3(Eigen::Matrix3d::Identity(), Vector3d(x, 0, 0));
}
static SE3 transz(double z)
{
  return SE3(Eigen::Matrix3d::Identity(), Vector3d(0, 0, z));
}

static Arm load_arm(const std::string & path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open " + path);
  Arm arm;
  std::string key;
  in >> key;
  int version = 0;
  in >> version;
  if (key != "robot-sim-model" || version != 1)
    throw std::runtime_error(path + ": not a robot-sim-model 1 file");
  std::size_t n = 0;
  while (in >> key)
  {
    if (key == "name")
      in >> arm.name;
    else if (key == "dh")
    {
      std::string dh;
      in >> dh;
      if (dh == "modified")
        arm.modified = true;
      else if (dh != "standard")
        throw std::runtime_error(path + ": unknown dh " + dh);
    }
    else if (key == "gravity")
      in >> arm.gravity[0] >> arm.gravity[1] >> arm.gravity[2];
    else if (key == "joints")
      in >> n;
    else if (key == "revolute" || key == "prismatic")
    {
      JointRow j;
      j.prismatic = key == "prismatic";
      in >> j.a >> j.alpha >> j.d >> j.theta >> j.mass >> j.com[0] >> j.com[1] >> j.com[2];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          in >> j.inertia(r, c);
      in >> j.viscous >> j.coulomb;
      if (!in)
        throw std::runtime_error(path + ": bad joint line");
      arm.joints.push_back(j);
    }
    else
      throw std::runtime_error(path + ": unknown key " + key);
  }
  if (arm.joints.size() != n || n == 0)
    throw std::runtime_error(path + ": joint count mismatch");

  pinocchio::Model & model = arm.model;
  model.name = arm.name;
  pinocchio::JointIndex parent = 0;
  SE3 post = SE3::Identity(); // what of T(i-1,i) follows joint i-1's motion (standard DH)
  for (std::size_t i = 0; i < n; ++i)
  {
    const JointRow & j = arm.joints[i];
    SE3 placement, body;
    if (arm.modified)
    {
      placement = rotx(j.alpha) * transx(j.a) * rotz(j.theta) * transz(j.d);
      body = SE3::Identity();
    }
    else
    {
      placement = post * rotz(j.theta) * transz(j.d);
      body = transx(j.a) * rotx(j.alpha);
    }
    const std::string jname = "q" + std::to_string(i + 1);
    pinocchio::JointIndex id;
    if (j.prismatic)
      id = model.addJoint(parent, pinocchio::JointModelPZ(), placement, jname);
    else
      id = model.addJoint(parent, pinocchio::JointModelRZ(), placement, jname);
    // The inertia about the COM; robot-sim's tensors are symmetric, take the mean anyway.
    const Eigen::Matrix3d sym = 0.5 * (j.inertia + j.inertia.transpose());
    const pinocchio::Inertia Y(j.mass, j.com, pinocchio::Symmetric3(sym));
    model.appendBodyToJoint(id, Y, body);
    parent = id;
    post = arm.modified ? SE3::Identity() : body;
  }
  model.gravity.linear(arm.gravity);
  model.gravity.angular().setZero();
  arm.viscous.resize(n);
  arm.coulomb.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    arm.viscous[i] = arm.joints[i].viscous;
    arm.coulomb[i] = arm.joints[i].coulomb;
  }
  return arm;
}

// ---- timing ----------------------------------------------------------------------------

// splitmix64, the same generator as examples/timing.rs, so both time the same states.
struct SplitMix64
{
  std::uint64_t s;
  explicit SplitMix64(std::uint64_t seed) : s(seed) {}
  std::uint64_t next()
  {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // uniform in [-1, 1)
  double sym() { return 2.0 * ((double)(next() >> 11) * 0x1.0p-53) - 1.0; }
};

static constexpr std::uint64_t kSeed = 0x5EED5EED2025ULL;
static constexpr int kStates = 64;
static constexpr double kDt = 1e-3;

struct States
{
  std::vector<VectorXd> q, v, a, tau;
};

// For each state k in order: q (in +-pi), then qd (+-2), qdd (+-5), tau (+-5), each joint 1..N.
static States make_states(int n)
{
  SplitMix64 rng(kSeed);
  States s;
  for (int k = 0; k < kStates; ++k)
  {
    VectorXd q(n), v(n), a(n), t(n);
    for (int i = 0; i < n; ++i)
      q[i] = M_PI * rng.sym();
    for (int i = 0; i < n; ++i)
      v[i] = 2.0 * rng.sym();
    for (int i = 0; i < n; ++i)
      a[i] = 5.0 * rng.sym();
    for (int i = 0; i < n; ++i)
      t[i] = 5.0 * rng.sym();
    s.q.push_back(q);
    s.v.push_back(v);
    s.a.push_back(a);
    s.tau.push_back(t);
  }
  return s;
}

// Keeps a value alive without letting the compiler fold the computation away.
template<typename T>
static inline void escape(const T & x)
{
  asm volatile("" : : "g"(&x) : "memory");
}

using Clock = std::chrono::steady_clock;

// ns per call: calls f(0), f(1), ... in batches lasting ~target_s; the median over batches.
template<typename F>
static double measure(F && f, double target_s, int batches, std::size_t & iters_out, double & min_out)
{
  std::size_t iters = 1;
  for (;;)
  {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < iters; ++i)
      f(i);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    if (dt >= 0.25 * target_s)
    {
      iters = std::max<std::size_t>(1, (std::size_t)((double)iters * target_s / dt));
      break;
    }
    iters *= 2;
  }
  std::vector<double> per_call;
  std::size_t offset = 0;
  for (int b = 0; b < batches; ++b)
  {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < iters; ++i)
      f(offset + i);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    per_call.push_back(dt * 1e9 / (double)iters);
    offset += iters;
  }
  std::sort(per_call.begin(), per_call.end());
  iters_out = iters;
  min_out = per_call.front();
  return per_call[per_call.size() / 2];
}

