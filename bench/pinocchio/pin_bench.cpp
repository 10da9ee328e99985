// pin_bench: builds a pinocchio::Model from robot-sim's numeric model description (written by
// convert.py) and either prints the dynamics at given states (`check`) or times Pinocchio's
// algorithms (`time`), as JSON lines.
//
//   pin_bench check MODEL.txt < STATES     one state per line: q... | qd... | qdd...
//   pin_bench time MODEL.txt [TARGET_MS [BATCHES]]
//
// The model (load_arm: how robot-sim's DH rows become Pinocchio joints and bodies), the
// timing states and the batch timer are in pin_arm.hpp, shared with pin_cg_bench.cpp.
//
// Friction: Pinocchio's rnea/aba have none. `check` adds tau_F = viscous qd + coulomb
// sign(qd) (sign(0) = 0) to rnea's output so that it compares with robot-sim's full tau;
// `time` times the frictionless algorithms.

#include "pin_arm.hpp"

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/rnea.hpp"

static double sign0(double x)
{
  return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0);
}

static void json_vec(std::ostream & o, const VectorXd & v)
{
  o << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i)
    o << (i ? "," : "") << v[i];
  o << "]";
}

static void json_mat(std::ostream & o, const MatrixXd & m)
{
  o << "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r)
  {
    o << (r ? "," : "");
    json_vec(o, m.row(r).transpose());
  }
  o << "]";
}

static VectorXd parse_vec(const std::string & s)
{
  std::istringstream in(s);
  std::vector<double> v;
  double x;
  while (in >> x)
  {
    v.push_back(x);
    if (in.peek() == ',')
      in.get();
  }
  return Eigen::Map<VectorXd>(v.data(), (Eigen::Index)v.size());
}

static int run_check(Arm & arm)
{
  const pinocchio::Model & model = arm.model;
  pinocchio::Data data(model);
  std::cout.precision(17);
  std::string line;
  while (std::getline(std::cin, line))
  {
    if (line.empty())
      continue;
    std::vector<std::string> parts;
    std::size_t start = 0, bar;
    while ((bar = line.find('|', start)) != std::string::npos)
    {
      parts.push_back(line.substr(start, bar - start));
      start = bar + 1;
    }
    parts.push_back(line.substr(start));
    if (parts.size() != 3)
      throw std::runtime_error("state line needs q | qd | qdd");
    const VectorXd q = parse_vec(parts[0]), v = parse_vec(parts[1]), a = parse_vec(parts[2]);
    if (q.size() != model.nq || v.size() != model.nv || a.size() != model.nv)
      throw std::runtime_error("state of the wrong size");
    VectorXd friction(model.nv);
    for (int i = 0; i < model.nv; ++i)
      friction[i] = arm.viscous[i] * v[i] + arm.coulomb[i] * sign0(v[i]);
    const VectorXd tau_rnea = pinocchio::rnea(model, data, q, v, a);
    const VectorXd g = pinocchio::computeGeneralizedGravity(model, data, q);
    const VectorXd nle = pinocchio::rnea(model, data, q, v, VectorXd::Zero(model.nv)) - g;
    pinocchio::crba(model, data, q);
    MatrixXd M = data.M;
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    const MatrixXd C = pinocchio::computeCoriolisMatrix(model, data, q, v);
    const VectorXd qdd_aba = pinocchio::aba(model, data, q, v, tau_rnea);
    std::cout << "{\"arm\":\"" << arm.name << "\",\"tau\":";
    json_vec(std::cout, tau_rnea + friction);
    std::cout << ",\"tau_rnea\":";
    json_vec(std::cout, tau_rnea);
    std::cout << ",\"F\":";
    json_vec(std::cout, friction);
    std::cout << ",\"g\":";
    json_vec(std::cout, g);
    std::cout << ",\"V\":";
    json_vec(std::cout, nle);
    std::cout << ",\"Cqd\":";
    json_vec(std::cout, C * v);
    std::cout << ",\"qdd_aba\":";
    json_vec(std::cout, qdd_aba);
    std::cout << ",\"M\":";
    json_mat(std::cout, M);
    std::cout << ",\"C\":";
    json_mat(std::cout, C);
    std::cout << "}\n";
  }
  return 0;
}

// ---- timing ----------------------------------------------------------------------------

static int run_time(Arm & arm, double target_ms, int batches)
{
  const pinocchio::Model & model = arm.model;
  pinocchio::Data data(model);
  const int n = model.nv;
  const States s = make_states(n);
  const double target_s = target_ms * 1e-3;
  const VectorXd zero = VectorXd::Zero(n);

  // RK4 workspace (allocated once; Eigen expressions below evaluate into it).
  VectorXd k1(n), k2(n), k3(n), k4(n), q2(n), v2(n), q3(n), v3(n), q4(n), v4(n), qn(n), vn(n);

  std::size_t iters = 0;
  double ns, min_ns = 0;
  auto report = [&](const char * algo, const char * call, double ns, std::size_t iters) {
    std::printf(
      "{\"impl\":\"pinocchio\",\"variant\":\"pinocchio-%s\",\"arm\":\"%s\",\"dof\":%d,"
      "\"algo\":\"%s\",\"call\":\"%s\",\"ns\":%.3f,\"min_ns\":%.3f,\"iters\":%zu,"
      "\"batches\":%d}\n",
      PINOCCHIO_VERSION, arm.name.c_str(), n, algo, call, ns, min_ns, iters, batches);
    std::fflush(stdout);
  };

  ns = measure(
    [&](std::size_t i) {
      const std::size_t k = i % kStates;
      escape(pinocchio::aba(model, data, s.q[k], s.v[k], s.tau[k]));
    },
    target_s, batches, iters, min_ns);
  report("fd", "aba", ns, iters);

  ns = measure(
    [&](std::size_t i) {
      const std::size_t k = i % kStates;
      escape(pinocchio::rnea(model, data, s.q[k], s.v[k], s.a[k]));
    },
    target_s, batches, iters, min_ns);
  report("id", "rnea", ns, iters);

  ns = measure(
    [&](std::size_t i) {
      const std::size_t k = i % kStates;
      escape(pinocchio::crba(model, data, s.q[k]));
    },
    target_s, batches, iters, min_ns);
  report("M", "crba (upper triangle)", ns, iters);

  ns = measure(
    [&](std::size_t i) {
      const std::size_t k = i % kStates;
      escape(pinocchio::computeCoriolisMatrix(model, data, s.q[k], s.v[k]));
    },
    target_s, batches, iters, min_ns);
  report("C", "computeCoriolisMatrix", ns, iters);

  ns = measure(
    [&](std::size_t i) {
      const std::size_t k = i % kStates;
      const VectorXd & q = s.q[k];
      const VectorXd & v = s.v[k];
      const double h = kDt, half = 0.5 * kDt;
      k1 = pinocchio::aba(model, data, q, v, zero);
      q2.noalias() = q + half * v;
      v2.noalias() = v + half * k1;
      k2 = pinocchio::aba(model, data, q2, v2, zero);
      q3.noalias() = q + half * v2;
      v3.noalias() = v + half * k2;
      k3 = pinocchio::aba(model, data, q3, v3, zero);
      q4.noalias() = q + h * v3;
      v4.noalias() = v + h * k3;
      k4 = pinocchio::aba(model, data, q4, v4, zero);
      qn.noalias() = q + (h / 6.0) * (v + 2.0 * (v2 + v3) + v4);
      vn.noalias() = v + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
      escape(qn);
      escape(vn);
    },
    target_s, batches, iters, min_ns);
  report("rk4", "4 aba + state update", ns, iters);
  return 0;
}

int main(int argc, char ** argv)
{
  try
  {
    if (argc < 3)
    {
      std::fprintf(
        stderr, "usage: pin_bench check MODEL.txt < STATES\n"
                "       pin_bench time MODEL.txt [TARGET_MS [BATCHES]]\n");
      return 2;
    }
    const std::string mode = argv[1];
    Arm arm = load_arm(argv[2]);
    if (mode == "check")
      return run_check(arm);
    if (mode == "time")
    {
      const double target_ms = argc > 3 ? std::atof(argv[3]) : 20.0;
      const int batches = argc > 4 ? std::atoi(argv[4]) : 31;
      return run_time(arm, target_ms, batches);
    }
    std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
    return 2;
  }
  catch (const std::exception & e)
  {
    std::fprintf(stderr, "pin_bench: %s\n", e.what());
    return 1;
  }
}
