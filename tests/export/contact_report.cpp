// SPDX-License-Identifier: GPL-3.0-or-later
// Loads each MJCF file given in the MuJoCo the simulator links (2.2.2), steps it STEPS times and
// prints which pairs of geoms touch after step REPORT_AT and how many contacts each makes, as
// tests/node/contact_report.mjs prints them for the current MuJoCo, so that the two can be compared
// line by line. Exits 1 naming the model when MuJoCo refuses it or warns, a state is not a number,
// or a model with listed pairs has a contact that is not one of them.
// usage: contact_report STEPS REPORT_AT MODEL.xml...
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <utility>

namespace {

std::string currentModel;

[[noreturn]] void fail(const std::string& problem) {
  std::cerr << "error: " << currentModel << ": " << problem << "\n";
  std::exit(1);
}

void onMujocoError(const char* message) {
  fail(std::string("MuJoCo ") + mj_versionString() + ": " + message);
}

void onMujocoWarning(const char* message) {
  fail(std::string("MuJoCo ") + mj_versionString() + " warned: " + message);
}

std::string geomName(const mjModel* m, int geom) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, geom);
  return name ? name : "geom" + std::to_string(geom);
}

void check(const mjModel* m, const mjData* d, int step) {
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(d->qpos[i])) fail("a state that is not a number after step " + std::to_string(step));
  for (int i = 0; i < m->nv; ++i)
    if (!std::isfinite(d->qvel[i])) fail("a state that is not a number after step " + std::to_string(step));
  for (int w = 0; w < mjNWARNING; ++w)
    if (d->warning[w].number > 0)
      fail("MuJoCo warned after step " + std::to_string(step) + ": " + mju_warningText(w, d->warning[w].lastinfo));
  if (m->npair == 0) return;
  std::set<std::pair<int, int>> listed;
  for (int p = 0; p < m->npair; ++p) listed.insert(std::minmax(m->pair_geom1[p], m->pair_geom2[p]));
  for (int i = 0; i < d->ncon; ++i)
    if (!listed.contains(std::minmax(d->contact[i].geom1, d->contact[i].geom2)))
      fail("a contact that is not a listed pair after step " + std::to_string(step) + ": " +
           geomName(m, d->contact[i].geom1) + " / " + geomName(m, d->contact[i].geom2));
}

// "a/b:N" for each pair of geoms (names in order) that makes N contacts, the pairs in order.
std::string contacts(const mjModel* m, const mjData* d) {
  std::map<std::string, int> count;
  for (int i = 0; i < d->ncon; ++i) {
    std::string a = geomName(m, d->contact[i].geom1), b = geomName(m, d->contact[i].geom2);
    if (b < a) std::swap(a, b);
    ++count[a + "/" + b];
  }
  std::string text;
  for (const auto& [pair, n] : count) text += " " + pair + ":" + std::to_string(n);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 3 ? std::atoi(argv[1]) : 0, reportAt = argc > 3 ? std::atoi(argv[2]) : 0;
  if (steps < 1 || reportAt < 1 || reportAt > steps) {
    std::cerr << "usage: contact_report STEPS REPORT_AT MODEL.xml...\n";
    return 2;
  }
  mju_user_error = onMujocoError;
  mju_user_warning = onMujocoWarning;
  std::cerr << "MuJoCo " << mj_versionString() << " (the simulator's)\n";
  for (int k = 3; k < argc; ++k) {
    currentModel = argv[k];
    char error[1000] = "";
    mjModel* m = mj_loadXML(argv[k], nullptr, error, sizeof error);
    if (!m) fail(std::string("MuJoCo ") + mj_versionString() + " refuses it: " + error);
    mjData* d = mj_makeData(m);
    if (!d) fail("MuJoCo cannot allocate its data");
    for (int step = 1; step <= steps; ++step) {
      mj_step(m, d);
      check(m, d, step);
      if (step == reportAt)
        std::cout << std::filesystem::path(argv[k]).filename().string() << ": " << m->nbody << " bodies, " << m->ngeom
                  << " geoms, " << m->npair << " listed pairs; after step " << step << ":" << contacts(m, d) << "\n";
    }
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  return 0;
}
