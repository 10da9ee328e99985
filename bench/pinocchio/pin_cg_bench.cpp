// pin_cg_bench: Pinocchio's own code generation (CppADCodeGen) as a peer of robot-sim's
// generated code. For one arm (the same pinocchio::Model as pin_bench, built by pin_arm.hpp):
//
//   1. generate: tape Pinocchio's aba, rnea and crba with CppAD::AD<CppAD::cg::CG<double>>
//      (Pinocchio's CodeGenABA / CodeGenRNEA / CodeGenCRBA), let CppADCodeGen write the C
//      sources of each taped function (saved under WORKDIR/src-ALGO/ for inspection);
//   2. compile: CppADCodeGen's GccCompiler, with its flags set to -O3 -march=native (its
//      default is -O2; Pinocchio's CodeGenBase::compileLib would use -Ofast), into
//      WORKDIR/cg_ALGO_ARM.so; then load it (dlopen, through CppADCodeGen's LinuxDynamicLib);
//   3. check: the generated functions against plain Pinocchio at the 64 timing states
//      (aba, rnea, crba and an RK4 step), max |cg - pinocchio| / max |pinocchio| per state;
//      exit status 1 if any exceeds 1e-9;
//   4. time (unless --check-only): each generated function called directly (the
//      ALGO_forward_zero symbol of the library, on pre-packed input arrays) and through
//      Pinocchio's evalFunction wrapper (copies q, v, tau into its input vector, a virtual
//      ForwardZero through CppADCodeGen's GenericModel, copies the output), plus an RK4 step
//      of four generated aba calls; the same states, batches and median as pin_bench.
//
//   pin_cg_bench MODEL.txt WORKDIR [--check-only] [--target-ms MS] [--batches N]
//
// Everything is printed as JSON lines on stdout ("record": "build", "check" or a timing line
// in pin_bench's format with "impl": "pinocchio-cg"); a human-readable summary on stderr.
// Environment: PIN_CG_CC, the C compiler's full path (default /usr/bin/gcc).
//
// Only the zero-order forward function (the value) is generated: Pinocchio's CodeGenABA and
// CodeGenRNEA would by default also generate their Jacobians, which nothing here uses and
// which would multiply the generation and compile times.

// Pinocchio requires its CppADCodeGen support header before any other Pinocchio header.
#include "pinocchio/codegen/cppadcg.hpp"
#include "pinocchio/codegen/cppadcg-algo.hpp"
#include <cppad/cg/configure.hpp> // CPPAD_CG_VERSION

#include "pin_arm.hpp"

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/rnea.hpp"

#include <cstdlib>
#include <filesystem>
#include <memory>

namespace fs = std::filesystem;

// The flags the generated C is compiled with (each file, and the link of the .so).
static const std::vector<std::string> kCompileFlags = {"-O3", "-march=native"};

// What the generated ALGO_forward_zero(in, out, atomics) looks like: `in` and `out` are arrays
// of pointers to the independent / dependent arrays (one each here). The models have no
// atomic functions, so the last argument is never used.
typedef void (*ForwardZeroFn)(
  const double * const *, double * const *, LangCAtomicFun);

// CppADCodeGen's C source generator with its (protected) source generation callable on its
// own, so that generating the C and compiling it can be timed apart. The library processor
// asks for the same sources when it compiles and gets this cached map.
struct SourceGen : CppAD::cg::ModelCSourceGen<double>
{
  SourceGen(CppAD::ADFun<CppAD::cg::CG<double>> & fun, const std::string & name)
  : CppAD::cg::ModelCSourceGen<double>(fun, name)
  {
  }
  const std::map<std::string, std::string> & sources()
  {
    return getSources(CppAD::cg::MultiThreadingType::NONE, nullptr);
  }
};

struct BuildTimes
{
  double tape_s = 0;    // AD model cast + taping the algorithm + CppAD's tape optimisation
  double source_s = 0;  // CppADCodeGen: the operation graph to C (in memory)
  double compile_s = 0; // gcc: every C file to an object, then the link of the .so
  double load_s = 0;    // dlopen + looking the model up
  std::uintmax_t source_bytes = 0;
  std::size_t source_files = 0;
};

static double seconds_since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One of Pinocchio's code generators (CodeGenABA<double>, ...) opened up: builds its library
// with our compiler flags and exposes the generated function for direct calls. The base's
// members used here (ad_fun, cgen_ptr, libcgen_ptr, dynamicLibManager_ptr, dynamicLib_ptr,
// build_jacobian, y, ...) are protected. build() does what CodeGenBase::initLib and
// compileLib do, with SourceGen as the source generator and our compiler flags.
template<typename Gen>
struct Compiled : Gen
{
  ForwardZeroFn forward_zero = nullptr;
  LangCAtomicFun no_atomics{};
  BuildTimes times;

  // `library` is the path of the library without extension; Pinocchio appends "_" + the
  // model's name. The time of the constructor (the AD model cast) is added to tape_s by
  // make_compiled() below.
  Compiled(const pinocchio::Model & model, const std::string & function, const std::string & library)
  : Gen(model, function, library)
  {
    this->build_jacobian = false; // the value only (see the top of this file)
  }

  void build(const std::string & workdir, const std::string & algo, const std::string & cc)
  {
    using namespace CppAD::cg;
    auto t0 = Clock::now();
    this->buildMap(); // tapes the algorithm on the AD scalar, optimises the tape
    times.tape_s += seconds_since(t0);

    // The C sources: generated here (and cached, so the compile below does not generate
    // them again), then written out for inspection (not timed).
    t0 = Clock::now();
    SourceGen * gen = new SourceGen(this->ad_fun, this->function_name);
    this->cgen_ptr.reset(gen);
    this->cgen_ptr->setCreateForwardZero(this->build_forward);
    this->cgen_ptr->setCreateJacobian(this->build_jacobian);
    this->libcgen_ptr.reset(new ModelLibraryCSourceGen<double>(*this->cgen_ptr));
    this->dynamicLibManager_ptr.reset(
      new DynamicModelLibraryProcessor<double>(*this->libcgen_ptr, this->library_name));
    std::map<std::string, std::string> all = gen->sources();
    for (const auto & f : this->libcgen_ptr->getLibrarySources())
      all.insert(f);
    times.source_s = seconds_since(t0);
    const std::string src = workdir + "/src-" + algo;
    fs::remove_all(src);
    fs::create_directories(src);
    for (const auto & f : all)
    {
      std::ofstream(src + "/" + f.first) << f.second;
      times.source_bytes += f.second.size();
      times.source_files += 1;
    }

    CppAD::cg::GccCompiler<double> compiler(cc);
    compiler.setCompileFlags(kCompileFlags);
    std::vector<std::string> lib_flags = kCompileFlags;
    lib_flags.push_back("-shared");
    lib_flags.push_back("-rdynamic");
    compiler.setCompileLibFlags(lib_flags);
    compiler.setTemporaryFolder(workdir + "/tmp-" + algo); // the object files (removed after)
    t0 = Clock::now();
    this->dynamicLibManager_ptr->createDynamicLibrary(compiler, false);
    times.compile_s = seconds_since(t0);

    t0 = Clock::now();
    this->loadLib(false); // the .so exists: no compile; loads the library and the model
    const std::string symbol =
      this->function_name + "_" + CppAD::cg::ModelCSourceGen<double>::FUNCTION_FORWAD_ZERO;
    forward_zero = reinterpret_cast<ForwardZeroFn>(this->dynamicLib_ptr->loadFunction(symbol));
    times.load_s = seconds_since(t0);
  }

  // The generated function itself: x = the packed input, y = the output.
  inline void direct(const double * x, double * y) const
  {
    const double * in[1] = {x};
    double * out[1] = {y};
    forward_zero(in, out, no_atomics);
  }

  // The output of the last evalFunction (Base::y).
  const VectorXd & output() const
  {
    return this->y;
  }
};

template<typename Gen>
static std::unique_ptr<Compiled<Gen>> make_compiled(
  const pinocchio::Model & model,
  const std::string & function,
  const std::string & workdir,
  const std::string & algo,
  const std::string & cc)
{
  const auto t0 = Clock::now();
  std::unique_ptr<Compiled<Gen>> g(new Compiled<Gen>(model, function, workdir + "/cg_" + algo));
  g->times.tape_s = seconds_since(t0);
  g->build(workdir, algo, cc);
  return g;
}

typedef Compiled<pinocchio::CodeGenABA<double>> CgAba;
typedef Compiled<pinocchio::CodeGenRNEA<double>> CgRnea;
typedef Compiled<pinocchio::CodeGenCRBA<double>> CgCrba;

// max |a - b| / max |b| (b the reference).
static double rel_diff(const VectorXd & a, const VectorXd & b)
{
  const double scale = std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

// The RK4 step of pin_bench.cpp (qdd = aba(q, v, 0), dt = kDt), on plain Pinocchio: the
// reference for the generated RK4 below. Returns [q_next; v_next].
static VectorXd rk4_plain(const pinocchio::Model & model, pinocchio::Data & data, const VectorXd & q, const VectorXd & v)
{
  const int n = model.nv;
  const VectorXd zero = VectorXd::Zero(n);
  const double h = kDt, half = 0.5 * kDt;
  const VectorXd k1 = pinocchio::aba(model, data, q, v, zero);
  const VectorXd q2 = q + half * v, v2 = v + half * k1;
  const VectorXd k2 = pinocchio::aba(model, data, q2, v2, zero);
  const VectorXd q3 = q + half * v2, v3 = v + half * k2;
  const VectorXd k3 = pinocchio::aba(model, data, q3, v3, zero);
  const VectorXd q4 = q + h * v3, v4 = v + h * k3;
  const VectorXd k4 = pinocchio::aba(model, data, q4, v4, zero);
  VectorXd out(2 * n);
  out.head(n) = q + (h / 6.0) * (v + 2.0 * (v2 + v3) + v4);
  out.tail(n) = v + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
  return out;
}

// The same RK4 step on the generated aba called directly. The generated function reads one
// packed input [q | v | tau]; each stage's state is computed straight into its own input
// buffer X[s] (tau part kept at zero), so the only copy is of the initial state into X[0].
struct CgRk4
{
  const CgAba & aba;
  int n;
  VectorXd X[4], K[4], qn, vn;

  CgRk4(const CgAba & aba, int n)
  : aba(aba)
  , n(n)
  , qn(n)
  , vn(n)
  {
    for (int s = 0; s < 4; ++s)
    {
      X[s] = VectorXd::Zero(3 * n);
      K[s] = VectorXd::Zero(n);
    }
  }

  inline void step(const VectorXd & q, const VectorXd & v)
  {
    const double h = kDt, half = 0.5 * kDt;
    X[0].head(n) = q;
    X[0].segment(n, n) = v;
    aba.direct(X[0].data(), K[0].data());
    X[1].head(n).noalias() = q + half * v;
    X[1].segment(n, n).noalias() = v + half * K[0];
    aba.direct(X[1].data(), K[1].data());
    X[2].head(n).noalias() = q + half * X[1].segment(n, n);
    X[2].segment(n, n).noalias() = v + half * K[1];
    aba.direct(X[2].data(), K[2].data());
    X[3].head(n).noalias() = q + h * X[2].segment(n, n);
    X[3].segment(n, n).noalias() = v + h * K[2];
    aba.direct(X[3].data(), K[3].data());
    qn.noalias() = q + (h / 6.0) * (v + 2.0 * (X[1].segment(n, n) + X[2].segment(n, n)) + X[3].segment(n, n));
    vn.noalias() = v + (h / 6.0) * (K[0] + 2.0 * (K[1] + K[2]) + K[3]);
  }
};

// The same RK4 step through evalFunction (as a user of CodeGenABA would write it, with the
// Eigen workspace of pin_bench's plain RK4).
struct EvalRk4
{
  CgAba & aba;
  int n;
  VectorXd zero, k1, k2, k3, k4, q2, v2, q3, v3, q4, v4, qn, vn;

  EvalRk4(CgAba & aba, int n)
  : aba(aba)
  , n(n)
  , zero(VectorXd::Zero(n))
  , k1(n), k2(n), k3(n), k4(n), q2(n), v2(n), q3(n), v3(n), q4(n), v4(n), qn(n), vn(n)
  {
  }

  inline void step(const VectorXd & q, const VectorXd & v)
  {
    const double h = kDt, half = 0.5 * kDt;
    aba.evalFunction(q, v, zero);
    k1 = aba.output();
    q2.noalias() = q + half * v;
    v2.noalias() = v + half * k1;
    aba.evalFunction(q2, v2, zero);
    k2 = aba.output();
    q3.noalias() = q + half * v2;
    v3.noalias() = v + half * k2;
    aba.evalFunction(q3, v3, zero);
    k3 = aba.output();
    q4.noalias() = q + h * v3;
    v4.noalias() = v + h * k3;
    aba.evalFunction(q4, v4, zero);
    k4 = aba.output();
    qn.noalias() = q + (h / 6.0) * (v + 2.0 * (v2 + v3) + v4);
    vn.noalias() = v + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
  }
};

// [a; b; c] as one vector (the generated functions' packed input).
static VectorXd pack(const VectorXd & a, const VectorXd & b, const VectorXd & c)
{
  VectorXd x(a.size() + b.size() + c.size());
  x << a, b, c;
  return x;
}

// crba's output: the upper triangle of M row by row, as CodeGenCRBA lays it out.
static VectorXd upper_rows(const MatrixXd & M)
{
  const Eigen::Index n = M.rows();
  VectorXd y(n * (n + 1) / 2);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i; j < n; ++j)
      y[k++] = M(i, j);
  return y;
}

static void print_build(const Arm & arm, const char * algo, const char * function, const BuildTimes & t)
{
  std::printf(
    "{\"impl\":\"pinocchio-cg\",\"record\":\"build\",\"variant\":\"%s\",\"arm\":\"%s\","
    "\"dof\":%d,\"algo\":\"%s\",\"function\":\"%s\",\"tape_s\":%.4f,\"source_s\":%.4f,"
    "\"compile_s\":%.4f,\"load_s\":%.4f,\"total_s\":%.4f,\"source_bytes\":%ju,"
    "\"source_files\":%zu,\"flags\":\"-O3 -march=native\"}\n",
    CPPAD_CG_VERSION, arm.name.c_str(), arm.model.nv, algo, function, t.tape_s, t.source_s,
    t.compile_s, t.load_s, t.tape_s + t.source_s + t.compile_s + t.load_s, t.source_bytes,
    t.source_files);
  std::fflush(stdout);
  std::fprintf(
    stderr, "pin_cg_bench %s %s: tape %.2f s, C source %.2f s (%.0f kB in %zu files), "
            "gcc -O3 -march=native %.2f s, load %.3f s\n",
    arm.name.c_str(), function, t.tape_s, t.source_s, t.source_bytes / 1e3, t.source_files,
    t.compile_s, t.load_s);
}

int main(int argc, char ** argv)
{
  try
  {
    if (argc < 3)
    {
      std::fprintf(
        stderr, "usage: pin_cg_bench MODEL.txt WORKDIR [--check-only] [--target-ms MS] "
                "[--batches N]\n");
      return 2;
    }
    double target_ms = 20.0;
    int batches = 31;
    bool timing = true;
    for (int i = 3; i < argc; ++i)
    {
      const std::string a = argv[i];
      if (a == "--check-only")
        timing = false;
      else if (a == "--target-ms" && i + 1 < argc)
        target_ms = std::atof(argv[++i]);
      else if (a == "--batches" && i + 1 < argc)
        batches = std::atoi(argv[++i]);
      else
        throw std::runtime_error("unknown argument " + a);
    }
    Arm arm = load_arm(argv[1]);
    const std::string workdir = fs::absolute(argv[2]).string();
    fs::create_directories(workdir);
    const char * cc_env = std::getenv("PIN_CG_CC");
    const std::string cc = cc_env && *cc_env ? cc_env : "/usr/bin/gcc";

    const pinocchio::Model & model = arm.model;
    pinocchio::Data data(model);
    const int n = model.nv;

    // 1-2. Generate, compile, load.
    auto aba = make_compiled<pinocchio::CodeGenABA<double>>(model, "aba", workdir, "aba", cc);
    print_build(arm, "fd", "aba", aba->times);
    auto rnea = make_compiled<pinocchio::CodeGenRNEA<double>>(model, "rnea", workdir, "rnea", cc);
    print_build(arm, "id", "rnea", rnea->times);
    auto crba = make_compiled<pinocchio::CodeGenCRBA<double>>(model, "crba", workdir, "crba", cc);
    print_build(arm, "M", "crba", crba->times);

    // The timing states, and the generated functions' packed inputs for them.
    const States s = make_states(n);
    std::vector<VectorXd> x_aba, x_rnea;
    for (int k = 0; k < kStates; ++k)
    {
      x_aba.push_back(pack(s.q[k], s.v[k], s.tau[k]));
      x_rnea.push_back(pack(s.q[k], s.v[k], s.a[k]));
    }
    VectorXd y_n(n), y_m(n * (n + 1) / 2);
    CgRk4 rk4(*aba, n);
    EvalRk4 rk4_eval(*aba, n);

    // 3. Check against plain Pinocchio, at every timing state. "direct" and "evalFunction"
    //    run the same generated code and must agree exactly.
    double d_fd = 0, d_id = 0, d_M = 0, d_rk4 = 0, d_eval = 0;
    for (int k = 0; k < kStates; ++k)
    {
      aba->direct(x_aba[k].data(), y_n.data());
      d_fd = std::max(d_fd, rel_diff(y_n, pinocchio::aba(model, data, s.q[k], s.v[k], s.tau[k])));
      aba->evalFunction(s.q[k], s.v[k], s.tau[k]);
      d_eval = std::max(d_eval, (aba->output() - y_n).cwiseAbs().maxCoeff());

      rnea->direct(x_rnea[k].data(), y_n.data());
      d_id = std::max(d_id, rel_diff(y_n, pinocchio::rnea(model, data, s.q[k], s.v[k], s.a[k])));
      rnea->evalFunction(s.q[k], s.v[k], s.a[k]);
      d_eval = std::max(d_eval, (rnea->output() - y_n).cwiseAbs().maxCoeff());

      crba->direct(s.q[k].data(), y_m.data());
      pinocchio::crba(model, data, s.q[k]);
      d_M = std::max(d_M, rel_diff(y_m, upper_rows(data.M)));
      crba->evalFunction(s.q[k]);
      d_eval = std::max(d_eval, (upper_rows(crba->M) - y_m).cwiseAbs().maxCoeff());

      rk4.step(s.q[k], s.v[k]);
      VectorXd got(2 * n);
      got << rk4.qn, rk4.vn;
      d_rk4 = std::max(d_rk4, rel_diff(got, rk4_plain(model, data, s.q[k], s.v[k])));
      rk4_eval.step(s.q[k], s.v[k]);
      d_eval = std::max(
        d_eval,
        std::max((rk4_eval.qn - rk4.qn).cwiseAbs().maxCoeff(), (rk4_eval.vn - rk4.vn).cwiseAbs().maxCoeff()));
    }
    const double tol = 1e-9;
    const bool ok = d_fd <= tol && d_id <= tol && d_M <= tol && d_rk4 <= tol && d_eval == 0.0;
    std::printf(
      "{\"impl\":\"pinocchio-cg\",\"record\":\"check\",\"arm\":\"%s\",\"dof\":%d,\"states\":%d,"
      "\"tol\":%g,\"max_rel\":{\"fd\":%.3e,\"id\":%.3e,\"M\":%.3e,\"rk4\":%.3e},"
      "\"eval_vs_direct_max_abs\":%.3e,\"ok\":%s}\n",
      arm.name.c_str(), n, kStates, tol, d_fd, d_id, d_M, d_rk4, d_eval, ok ? "true" : "false");
    std::fflush(stdout);
    std::fprintf(
      stderr, "pin_cg_bench %s: generated vs plain Pinocchio at %d states, max rel diff: "
              "aba %.1e, rnea %.1e, crba %.1e, rk4 %.1e (direct vs evalFunction: %.1e) %s\n",
      arm.name.c_str(), kStates, d_fd, d_id, d_M, d_rk4, d_eval, ok ? "OK" : "MISMATCH");
    if (!ok)
      return 1;
    if (!timing)
      return 0;

    // 4. Timing, as pin_bench's run_time.
    const double target_s = target_ms * 1e-3;
    std::size_t iters = 0;
    double ns, min_ns = 0;
    auto report = [&](const char * variant, const char * algo, const char * call) {
      std::printf(
        "{\"impl\":\"pinocchio-cg\",\"variant\":\"%s\",\"arm\":\"%s\",\"dof\":%d,"
        "\"algo\":\"%s\",\"call\":\"%s\",\"ns\":%.3f,\"min_ns\":%.3f,\"iters\":%zu,"
        "\"batches\":%d}\n",
        variant, arm.name.c_str(), n, algo, call, ns, min_ns, iters, batches);
      std::fflush(stdout);
    };

    // Direct calls of the generated functions.
    ns = measure(
      [&](std::size_t i) {
        aba->direct(x_aba[i % kStates].data(), y_n.data());
        escape(y_n[0]);
      },
      target_s, batches, iters, min_ns);
    report("direct", "fd", "aba_forward_zero");
    ns = measure(
      [&](std::size_t i) {
        rnea->direct(x_rnea[i % kStates].data(), y_n.data());
        escape(y_n[0]);
      },
      target_s, batches, iters, min_ns);
    report("direct", "id", "rnea_forward_zero");
    ns = measure(
      [&](std::size_t i) {
        crba->direct(s.q[i % kStates].data(), y_m.data());
        escape(y_m[0]);
      },
      target_s, batches, iters, min_ns);
    report("direct", "M", "crba_forward_zero (upper triangle)");
    ns = measure(
      [&](std::size_t i) {
        const std::size_t k = i % kStates;
        rk4.step(s.q[k], s.v[k]);
        escape(rk4.qn);
        escape(rk4.vn);
      },
      target_s, batches, iters, min_ns);
    report("direct", "rk4", "4 aba_forward_zero + state update");

    // Through Pinocchio's evalFunction wrappers.
    ns = measure(
      [&](std::size_t i) {
        const std::size_t k = i % kStates;
        aba->evalFunction(s.q[k], s.v[k], s.tau[k]);
        escape(aba->output());
      },
      target_s, batches, iters, min_ns);
    report("evalFunction", "fd", "CodeGenABA::evalFunction");
    ns = measure(
      [&](std::size_t i) {
        const std::size_t k = i % kStates;
        rnea->evalFunction(s.q[k], s.v[k], s.a[k]);
        escape(rnea->output());
      },
      target_s, batches, iters, min_ns);
    report("evalFunction", "id", "CodeGenRNEA::evalFunction");
    ns = measure(
      [&](std::size_t i) {
        crba->evalFunction(s.q[i % kStates]);
        escape(crba->M);
      },
      target_s, batches, iters, min_ns);
    report("evalFunction", "M", "CodeGenCRBA::evalFunction (upper triangle)");
    ns = measure(
      [&](std::size_t i) {
        const std::size_t k = i % kStates;
        rk4_eval.step(s.q[k], s.v[k]);
        escape(rk4_eval.qn);
        escape(rk4_eval.vn);
      },
      target_s, batches, iters, min_ns);
    report("evalFunction", "rk4", "4 CodeGenABA::evalFunction + state update");
    return 0;
  }
  catch (const std::exception & e)
  {
    std::fprintf(stderr, "pin_cg_bench: %s\n", e.what());
    return 1;
  }
}
