#include <map>

#include "handeye_ata/core/error.h"
#include "handeye_ata/solvers/ata.h"
#include "handeye_ata/solvers/daniilidis.h"
#include "handeye_ata/solvers/idq.h"
#include "handeye_ata/solvers/park.h"
#include "handeye_ata/solvers/solver.h"
#include "handeye_ata/solvers/tsai.h"

namespace handeye_ata {

namespace {
struct Entry {
  std::string name;
  SolverFunction solve;
};

const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = {
      {"ata", solveAta}, {"idq", solveIdq}, {"tsai", solveTsai}, {"park", solvePark}, {"daniilidis", solveDaniilidis},
  };
  return entries;
}
}  // namespace

const std::vector<std::string>& solverNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : registry()) n.push_back(e.name);
    return n;
  }();
  return names;
}

const SolverFunction& findSolver(const std::string& name) {
  for (const auto& e : registry()) {
    if (e.name == name) return e.solve;
  }
  std::string known;
  for (const auto& n : solverNames()) known += (known.empty() ? "" : ", ") + n;
  throw HandEyeError("unknown method '" + name + "' (known: " + known + ")");
}

}  // namespace handeye_ata
