/* mj_timer: MuJoCo's side of bench/mujoco (see run.sh beside this file).
 *
 *   mj_timer MODEL (.urdf or .xml) --q0 a,b,... [--check-steps N] [--sample-every K]
 *            [--batches B] [--target-ms MS]
 *
 * Loads MODEL, sets RK4, dt = 1e-3, contact and joint-limit constraints off, zero
 * control, qpos = q0, qvel = 0, and prints (one "key values..." line each):
 *   nq, nv, joint NAME (in qpos order), gravity, mass (total), options,
 *   sample STEP q... qd...     every K steps of the first N (the trajectory check),
 *   batch STEPS CPU_NS WALL_NS  one line per timing batch (mj_step loops from q0 again),
 *   ns_per_step MEDIAN_CPU MIN_CPU MAX_CPU MEDIAN_WALL, warnings COUNT.
 * Timing: B batches of mj_step loops, each about MS ms long (the step count is calibrated
 * once); per batch the thread's CPU time (CLOCK_THREAD_CPUTIME_ID) and the wall time.
 */
#include <mujoco/mujoco.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ns(clockid_t clk) {
  struct timespec ts;
  clock_gettime(clk, &ts);
  return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void* a, const void* b) {
  double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

static void reset(const mjModel* m, mjData* d, const double* q0) {
  mj_resetData(m, d);
  for (int i = 0; i < m->nq; i++) d->qpos[i] = q0[i];
  for (int i = 0; i < m->nv; i++) d->qvel[i] = 0;
  mj_forward(m, d);
}

static void print_state(const char* tag, long step, const mjModel* m, const mjData* d) {
  printf("%s %ld", tag, step);
  for (int i = 0; i < m->nq; i++) printf(" %.17g", d->qpos[i]);
  for (int i = 0; i < m->nv; i++) printf(" %.17g", d->qvel[i]);
  printf("\n");
}

static int warnings(const mjData* d) {
  int n = 0;
  for (int i = 0; i < mjNWARNING; i++) n += d->warning[i].number;
  return n;
}

int main(int argc, char** argv) {
  const char* path = NULL;
  const char* q0s = NULL;
  long check_steps = 1000, sample_every = 100;
  int batches = 21;
  double target_ms = 50;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--q0") && i + 1 < argc) q0s = argv[++i];
    else if (!strcmp(argv[i], "--check-steps") && i + 1 < argc) check_steps = atol(argv[++i]);
    else if (!strcmp(argv[i], "--sample-every") && i + 1 < argc) sample_every = atol(argv[++i]);
    else if (!strcmp(argv[i], "--batches") && i + 1 < argc) batches = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--target-ms") && i + 1 < argc) target_ms = atof(argv[++i]);
    else if (argv[i][0] != '-' && !path) path = argv[i];
    else { fprintf(stderr, "mj_timer: bad argument %s\n", argv[i]); return 2; }
  }
  if (!path || !q0s || sample_every < 1) {
    fprintf(stderr, "usage: mj_timer MODEL --q0 a,b,... [--check-steps N] [--sample-every K] "
                    "[--batches B] [--target-ms MS]\n");
    return 2;
  }

  char err[1000] = "";
  mjModel* m = mj_loadXML(path, NULL, err, sizeof err);
  if (!m) { fprintf(stderr, "mj_timer: %s: %s\n", path, err); return 1; }
  if (err[0]) fprintf(stderr, "mj_timer: warning: %s\n", err);
  if (m->nq != m->nv) { fprintf(stderr, "mj_timer: nq %d != nv %d (free/ball joints?)\n", m->nq, m->nv); return 1; }

  m->opt.integrator = mjINT_RK4;
  m->opt.timestep = 1e-3;
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT;

  double* q0 = calloc(m->nq, sizeof(double));
  int n = 0;
  for (const char* s = q0s; *s && n < m->nq; n++) {
    char* end;
    q0[n] = strtod(s, &end);
    if (end == s) break;
    s = *end == ',' ? end + 1 : end;
  }
  if (n != m->nq) { fprintf(stderr, "mj_timer: --q0 has %d values, the model has nq = %d\n", n, m->nq); return 2; }

  printf("mujoco %s\n", mj_versionString());
  printf("nq %d\nnv %d\nnbody %d\nngeom %d\n", m->nq, m->nv, m->nbody, m->ngeom);
  for (int j = 0; j < m->njnt; j++) printf("joint %s\n", mj_id2name(m, mjOBJ_JOINT, j));
  printf("gravity %.17g %.17g %.17g\n", m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  double mass = 0, armature = 0, damping = 0, frictionloss = 0, stiffness = 0;
  for (int b = 1; b < m->nbody; b++) mass += m->body_mass[b];
  for (int i = 0; i < m->nv; i++) {
    armature += m->dof_armature[i];
    damping += m->dof_damping[i];
    frictionloss += m->dof_frictionloss[i];
  }
  for (int j = 0; j < m->njnt; j++) stiffness += m->jnt_stiffness[j];
  printf("mass %.17g\n", mass);
  printf("dof_sums armature %g damping %g frictionloss %g stiffness %g\n", armature, damping,
         frictionloss, stiffness);
  printf("options integrator %d timestep %g disableflags %d enableflags %d\n", m->opt.integrator,
         m->opt.timestep, m->opt.disableflags, m->opt.enableflags);

  mjData* d = mj_makeData(m);

  /* Trajectory check: the state every sample_every steps of the first check_steps. */
  reset(m, d, q0);
  print_state("sample", 0, m, d);
  for (long s = 1; s <= check_steps; s++) {
    mj_step(m, d);
    if (s % sample_every == 0 || s == check_steps) print_state("sample", s, m, d);
  }
  printf("constraints_at_end nefc %d ncon %d\n", d->nefc, d->ncon);

  /* Timing. Calibrate the batch length once, then B batches, each from q0 again. */
  if (batches > 0) {
    reset(m, d, q0);
    long calib = 1000;
    double t0 = now_ns(CLOCK_THREAD_CPUTIME_ID);
    for (long s = 0; s < calib; s++) mj_step(m, d);
    double per = (now_ns(CLOCK_THREAD_CPUTIME_ID) - t0) / calib;
    long steps = (long)(target_ms * 1e6 / per);
    if (steps < 100) steps = 100;
    double* cpu = calloc(batches, sizeof(double));
    double* wall = calloc(batches, sizeof(double));
    for (int b = 0; b < batches; b++) {
      reset(m, d, q0);
      double c0 = now_ns(CLOCK_THREAD_CPUTIME_ID), w0 = now_ns(CLOCK_MONOTONIC);
      for (long s = 0; s < steps; s++) mj_step(m, d);
      double c1 = now_ns(CLOCK_THREAD_CPUTIME_ID), w1 = now_ns(CLOCK_MONOTONIC);
      cpu[b] = (c1 - c0) / steps;
      wall[b] = (w1 - w0) / steps;
      printf("batch %ld %.1f %.1f\n", steps, c1 - c0, w1 - w0);
    }
    qsort(cpu, batches, sizeof(double), cmp_double);
    qsort(wall, batches, sizeof(double), cmp_double);
    printf("ns_per_step %.2f %.2f %.2f %.2f\n", cpu[batches / 2], cpu[0], cpu[batches - 1],
           wall[batches / 2]);
    free(cpu);
    free(wall);
  }
  printf("warnings %d\n", warnings(d));

  mj_deleteData(d);
  mj_deleteModel(m);
  free(q0);
  return 0;
}
