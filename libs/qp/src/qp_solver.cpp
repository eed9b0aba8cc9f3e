// The public API of the QP solver: QpSolver forwards to QpSolver::Impl, whose
// parts live in the qp_*.cpp files listed in qp_solver_impl.hpp.
#include "ironflight/qp/qp_solver.hpp"

#include "qp_solver_impl.hpp"

#include <algorithm>
#include <utility>
#include <vector>

namespace ironflight::qp {

namespace {

bool samePattern(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  if (!a.isCompressed() || !b.isCompressed()) return false;
  return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr());
}

}  // namespace

const char* toString(QpStatus status) {
  switch (status) {
    case QpStatus::Solved: return "Solved";
    case QpStatus::PrimalInfeasible: return "PrimalInfeasible";
    case QpStatus::DualInfeasible: return "DualInfeasible";
    case QpStatus::IterationLimit: return "IterationLimit";
    case QpStatus::NumericalFailure: return "NumericalFailure";
    case QpStatus::InvalidProblem: return "InvalidProblem";
  }
  return "Unknown";
}

QpSolver::QpSolver() : impl_(std::make_unique<Impl>()) {}
QpSolver::~QpSolver() = default;
QpSolver::QpSolver(QpSolver&&) noexcept = default;
QpSolver& QpSolver::operator=(QpSolver&&) noexcept = default;

void QpSolver::setup(const QpProblem& problem, const QpSettings& settings) {
  impl_->prob = problem;
  impl_->set = settings;
  impl_->fullSetup();
}

void QpSolver::updateVectors(const VectorXd& q, const VectorXd& l, const VectorXd& u) {
  Impl& s = *impl_;
  if (!s.valid) {  // nothing reusable: validate the whole problem again
    s.prob.q = q;
    s.prob.l = l;
    s.prob.u = u;
    s.fullSetup();
    return;
  }
  s.prob.q = q;
  s.prob.l = l;
  s.prob.u = u;
  s.invalid_message = validateProblem(s.prob);
  if (!s.invalid_message.empty()) {
    s.valid = false;
    return;
  }
  std::vector<int> old_kind = s.row_kind;
  s.classifyRows();
  if (s.row_kind != old_kind) {  // stacked pattern changed: full rebuild
    s.fullSetup();
    return;
  }
  s.fillB();
  s.computeCostScaling();
  s.applyScaling();
}

void QpSolver::updateMatrices(const SparseMatrix& P, const SparseMatrix& A) { impl_->updateMatrices(P, A, false); }

void QpSolver::Impl::updateMatrices(const SparseMatrix& P, const SparseMatrix& A, bool vector_update_follows) {
  // Compressed copies only of inputs that are not compressed already.
  SparseMatrix p_compressed, a_compressed;
  const SparseMatrix* pc = &P;
  const SparseMatrix* ac = &A;
  if (!P.isCompressed()) {
    p_compressed = P;
    p_compressed.makeCompressed();
    pc = &p_compressed;
  }
  if (!A.isCompressed()) {
    a_compressed = A;
    a_compressed.makeCompressed();
    ac = &a_compressed;
  }
  const bool same_p = samePattern(*pc, prob.P), same_a = samePattern(*ac, prob.A);
  const bool same = valid && same_p && (same_a || (ac->rows() == 0 && prob.A.rows() == 0));
  // A kept pattern only takes the new values (no copy of the index arrays).
  if (same_p) std::copy(pc->valuePtr(), pc->valuePtr() + pc->nonZeros(), prob.P.valuePtr());
  else prob.P = *pc;
  if (same_a) std::copy(ac->valuePtr(), ac->valuePtr() + ac->nonZeros(), prob.A.valuePtr());
  else prob.A = *ac;
  if (!same) {
    fullSetup();
    return;
  }
  // The vector update that follows validates the whole problem (and leaves the solver invalid, not using
  // anything computed here, if these values are bad): one validation per updateValues().
  if (!vector_update_follows) {
    invalid_message = validateProblem(prob);
    if (!invalid_message.empty()) {
      valid = false;
      return;
    }
  }
  fillPuValues();
  fillStackedValues();
  computeScaling(/*from_current=*/true);
  if (!vector_update_follows) applyScaling();
}

void QpSolver::updateValues(const VectorXd& q, const VectorXd& l, const VectorXd& u) { updateVectors(q, l, u); }

void QpSolver::updateValues(const VectorXd& q, const VectorXd& l, const VectorXd& u, const SparseMatrix& P,
                            const SparseMatrix& A) {
  // Matrices first: a pattern change re-runs setup() with the stored vectors,
  // which the vector update then overwrites. The vector update ends with
  // applyScaling() on every path that keeps the solver valid (or rebuilds
  // everything), so the matrix update leaves it out.
  impl_->updateMatrices(P, A, true);
  updateVectors(q, l, u);
}

void QpSolver::updateSettings(const QpSettings& settings) {
  const bool rescale = settings.scaling_iterations != impl_->set.scaling_iterations;
  impl_->set = settings;
  if (rescale && impl_->valid) {
    impl_->computeScaling();
    impl_->applyScaling();
  }
}

void QpSolver::warmStart(const VectorXd& x, const VectorXd& y) {
  Impl& s = *impl_;
  if (!s.valid || x.size() != s.n || y.size() != s.m || !x.allFinite() || !y.allFinite()) {
    s.has_warm = false;  // unusable guess: next solve starts cold
    return;
  }
  s.warm_x = x;
  s.warm_y = y;
  s.has_warm = true;
}

QpResult QpSolver::solve() { return impl_->run(); }

const QpProblem& QpSolver::problem() const { return impl_->prob; }
const QpSettings& QpSolver::settings() const { return impl_->set; }
int QpSolver::symbolicAnalysisCount() const { return impl_->symbolic_count; }

QpResult solveQp(const QpProblem& problem, const QpSettings& settings) {
  QpSolver solver;
  solver.setup(problem, settings);
  return solver.solve();
}

}  // namespace ironflight::qp
