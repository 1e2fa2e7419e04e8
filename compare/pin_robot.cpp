// Pinocchio's ABA, RNEA and CRBA timed on a model in the text form of ../shared/anchors/native/dump_model.py
// (one line per joint: kind parent axis(3) placement R(9, rows) t(3) mass lever(3) inertia(xx xy yy xz yz zz)),
// compiled header-only with -march=native: see compare/pin_robot.sh. Prints one line per algorithm:
//   pin algo=<aba|rnea|crba> model=<label> nv=<> ns_per_call=<median of 9 batches of 20,000 calls over 64 states>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

using namespace pinocchio;

static JointIndex add_joint(Model& model, const std::string& kind, int parent, const Eigen::Vector3d& axis,
                            const SE3& place) {
  const std::string name = "joint" + std::to_string(model.njoints);
  const bool x = axis == Eigen::Vector3d::UnitX(), y = axis == Eigen::Vector3d::UnitY(), z = axis == Eigen::Vector3d::UnitZ();
  if (kind == "F") return model.addJoint(parent, JointModelFreeFlyer(), place, name);
  if (kind == "R") {
    if (x) return model.addJoint(parent, JointModelRX(), place, name);
    if (y) return model.addJoint(parent, JointModelRY(), place, name);
    if (z) return model.addJoint(parent, JointModelRZ(), place, name);
    return model.addJoint(parent, JointModelRevoluteUnaligned(axis), place, name);
  }
  if (x) return model.addJoint(parent, JointModelPX(), place, name);
  if (y) return model.addJoint(parent, JointModelPY(), place, name);
  if (z) return model.addJoint(parent, JointModelPZ(), place, name);
  return model.addJoint(parent, JointModelPrismaticUnaligned(axis), place, name);
}

static double median_ns(const std::function<void(int)>& call) {
  const int iters = 20000;
  std::vector<double> t;
  for (int b = 0; b < 9; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < iters; ++i) call(i & 63);
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / iters);
  }
  std::sort(t.begin(), t.end());
  return t[4];
}

int main(int argc, char** argv) {
  if (argc < 3) { std::fprintf(stderr, "usage: pin_robot <model.txt> <label>\n"); return 2; }
  std::ifstream in(argv[1]);
  int nq = 0, nv = 0;
  in >> nq >> nv;
  Model model;
  std::string kind;
  int parent = 0;
  while (in >> kind >> parent) {
    double a[3], r[9], t[3], mass, c[3], i6[6];
    for (double& v : a) in >> v;
    for (double& v : r) in >> v;
    for (double& v : t) in >> v;
    in >> mass;
    for (double& v : c) in >> v;
    for (double& v : i6) in >> v;
    SE3 place;
    place.rotation() << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    place.translation() << t[0], t[1], t[2];
    const JointIndex j = add_joint(model, kind, parent, Eigen::Vector3d(a[0], a[1], a[2]), place);
    Eigen::Matrix3d inertia;
    inertia << i6[0], i6[1], i6[3], i6[1], i6[2], i6[4], i6[3], i6[4], i6[5];
    model.appendBodyToJoint(j, Inertia(mass, Eigen::Vector3d(c[0], c[1], c[2]), inertia));
  }
  Data data(model);
  std::vector<Eigen::VectorXd> qs, vs, ws;
  for (int k = 0; k < 64; ++k) {
    qs.push_back(randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq)));
    vs.push_back(Eigen::VectorXd::Random(model.nv));
    ws.push_back(Eigen::VectorXd::Random(model.nv));
  }
  double sink = 0;
  const double aba_ns = median_ns([&](int k) { aba(model, data, qs[k], vs[k], ws[k]); sink += data.ddq[0]; });
  const double rnea_ns = median_ns([&](int k) { rnea(model, data, qs[k], vs[k], ws[k]); sink += data.tau[0]; });
  const double crba_ns = median_ns([&](int k) { crba(model, data, qs[k]); sink += data.M(0, 0); });
  std::printf("pin algo=aba model=%s nv=%d ns_per_call=%.1f\n", argv[2], (int)model.nv, aba_ns);
  std::printf("pin algo=rnea model=%s nv=%d ns_per_call=%.1f\n", argv[2], (int)model.nv, rnea_ns);
  std::printf("pin algo=crba model=%s nv=%d ns_per_call=%.1f\n", argv[2], (int)model.nv, crba_ns);
  std::fprintf(stderr, "(sink %g)\n", sink);
}
