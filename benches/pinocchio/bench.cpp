// Pinocchio timings on the same host and the same robots as benches/dynamics.rs (see README.md):
// 256 random states (q in the limits, qd in [-2,2], qdd/tau in [-5,5]), per-call time of batches
// cycling through the states (as divan does); prints the fastest and the median batch.
// Pinocchio is used header-only, so its algorithms are compiled with this file's flags.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <chrono>
#include <random>
#include <fstream>
#include <algorithm>
#include <cstdio>

using namespace pinocchio;
typedef Eigen::VectorXd V;

static Model load(const char *path) {
  Model m;
  std::ifstream in(path);
  int parent, k; double sign;
  std::vector<JointIndex> ids;
  int i = 0;
  while (in >> parent >> k >> sign) {
    Eigen::Matrix3d R; Eigen::Vector3d t, c; Eigen::Matrix3d I; double mass, lo, hi;
    for (int a = 0; a < 3; a++) for (int b = 0; b < 3; b++) in >> R(a, b);
    for (int a = 0; a < 3; a++) in >> t(a);
    in >> mass;
    for (int a = 0; a < 3; a++) in >> c(a);
    for (int a = 0; a < 3; a++) for (int b = 0; b < 3; b++) in >> I(a, b);
    in >> lo >> hi;
    JointIndex p = parent < 0 ? 0 : ids[parent];
    SE3 X(R, t);
    std::string name = "j" + std::to_string(i++);
    JointIndex id;
    if (sign < 0) { Eigen::Vector3d ax = Eigen::Vector3d::Zero(); ax[k] = -1; id = m.addJoint(p, JointModelRevoluteUnaligned(ax), X, name); }
    else if (k == 0) id = m.addJoint(p, JointModelRX(), X, name);
    else if (k == 1) id = m.addJoint(p, JointModelRY(), X, name);
    else id = m.addJoint(p, JointModelRZ(), X, name);
    m.lowerPositionLimit[m.joints[id].idx_q()] = lo;
    m.upperPositionLimit[m.joints[id].idx_q()] = hi;
    m.appendBodyToJoint(id, Inertia(mass, c, I));
    ids.push_back(id);
  }
  return m;
}

template <class F> static void time(const char *robot, const char *what, F f) {
  const int samples = 200;
  std::vector<double> per;
  int iters = 64;
  // calibrate: batch of at least ~20 us
  for (;;) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < iters; k++) f(k);
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt > 2e-5) break;
    iters *= 2;
  }
  for (int s = 0; s < samples; s++) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < iters; k++) f(s * iters + k);
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    per.push_back(dt / iters * 1e9);
  }
  std::sort(per.begin(), per.end());
  std::printf("%-10s %-14s fastest %8.1f ns  median %8.1f ns\n", robot, what, per[0], per[samples / 2]);
}

int main(int argc, char **argv) {
  for (int r = 1; r < argc; r++) {
    std::string arg = argv[r];
    Model model;
    std::string name;
    model = load(arg.c_str());
    name = arg.substr(arg.find_last_of('/') + 1);
    name = name.substr(0, name.size() - 4);
    Data data(model);
    std::mt19937_64 g(1);
    const int N = 256;
    std::vector<V> qs, vs, as;
    for (int s = 0; s < N; s++) {
      V q(model.nq), v(model.nv), a(model.nv);
      for (int i = 0; i < model.nq; i++) {
        double lo = model.lowerPositionLimit[i], hi = model.upperPositionLimit[i];
        if (!std::isfinite(lo) || lo < -1e10) lo = -M_PI;
        if (!std::isfinite(hi) || hi > 1e10) hi = M_PI;
        q[i] = std::uniform_real_distribution<double>(lo, hi)(g);
      }
      for (int i = 0; i < model.nv; i++) v[i] = std::uniform_real_distribution<double>(-2, 2)(g);
      for (int i = 0; i < model.nv; i++) a[i] = std::uniform_real_distribution<double>(-5, 5)(g);
      qs.push_back(q); vs.push_back(v); as.push_back(a);
    }
    std::printf("# %s nq=%d nv=%d\n", name.c_str(), model.nq, model.nv);
    volatile double sink = 0;
    const char *n = name.c_str();
    time(n, "rnea", [&](int k) { sink = rnea(model, data, qs[k % N], vs[k % N], as[k % N])[0]; });
    time(n, "crba_local", [&](int k) { sink = crba(model, data, qs[k % N], Convention::LOCAL)(0, 0); });
    time(n, "crba_world", [&](int k) { sink = crba(model, data, qs[k % N], Convention::WORLD)(0, 0); });
    time(n, "aba_local", [&](int k) { sink = aba(model, data, qs[k % N], vs[k % N], as[k % N], Convention::LOCAL)[0]; });
    time(n, "aba_world", [&](int k) { sink = aba(model, data, qs[k % N], vs[k % N], as[k % N], Convention::WORLD)[0]; });
    time(n, "regressor", [&](int k) { sink = computeJointTorqueRegressor(model, data, qs[k % N], vs[k % N], as[k % N])(0, 0); });
  }
}
