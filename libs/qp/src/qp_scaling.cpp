// Scaling: Ruiz equilibration of the KKT matrix and the cost scaling,
//   x = D x̃, z = E z̃ / c, s = s̃ / E, cost × c.
#include "qp_solver_impl.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ironflight::qp {

using detail::infNorm;

// Ruiz equilibration of [P A_cᵀ; A_c 0] followed by a cost scaling.
// from_current: new values of the same pattern (updateMatrices); the passes
// start from the current D, E and only kRefreshScalingPasses are run (an
// MPC's matrices change little from cycle to cycle; 15 passes from scratch
// were ~10 % of bench_mpc's time once a solve took one factorisation).
void QpSolver::Impl::computeScaling(bool from_current) {
  if (!from_current || D.size() != n || E.size() != mc) {
    from_current = false;
    D = VectorXd::Ones(n);
    E = VectorXd::Ones(mc);
  }
  std::vector<double> pv(Pu.valuePtr(), Pu.valuePtr() + Pu.nonZeros());
  std::vector<double> av(Ac.valuePtr(), Ac.valuePtr() + Ac.nonZeros());
  if (from_current) {
    for (int j = 0; j < n; ++j) {
      for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p) pv[p] *= D[Pu.innerIndexPtr()[p]] * D[j];
      for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p) av[p] *= E[Ac.innerIndexPtr()[p]] * D[j];
    }
  }
  const int passes = from_current ? std::min(set.scaling_iterations, kRefreshScalingPasses) : set.scaling_iterations;
  VectorXd cx(n), cz(mc);
  auto clip = [](double norm) {
    if (norm < 1e-4) return 1.0;  // empty / tiny column: leave alone
    return std::clamp(1.0 / std::sqrt(norm), 1e-4, 1e4);
  };
  for (int it = 0; it < passes; ++it) {
    cx.setZero();
    cz.setZero();
    for (int j = 0; j < n; ++j) {
      for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p) {
        const int i = Pu.innerIndexPtr()[p];
        const double a = std::abs(pv[p]);
        cx[j] = std::max(cx[j], a);
        cx[i] = std::max(cx[i], a);
      }
      for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p) {
        const int k = Ac.innerIndexPtr()[p];
        const double a = std::abs(av[p]);
        cx[j] = std::max(cx[j], a);
        cz[k] = std::max(cz[k], a);
      }
    }
    VectorXd dx(n), dz(mc);
    for (int j = 0; j < n; ++j) dx[j] = clip(cx[j]);
    for (int k = 0; k < mc; ++k) dz[k] = clip(cz[k]);
    for (int j = 0; j < n; ++j) {
      for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p)
        pv[p] *= dx[Pu.innerIndexPtr()[p]] * dx[j];
      for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p)
        av[p] *= dz[Ac.innerIndexPtr()[p]] * dx[j];
    }
    D.array() *= dx.array();
    E.array() *= dz.array();
  }
  // Keep the scaling of the two stacked copies of a two-sided row identical
  // (they are identical by construction, up to rounding).
  computeCostScaling();
}

void QpSolver::Impl::computeCostScaling() {
  // c = 1 / max(mean column norm of D P D, ‖D q‖∞), clipped.
  VectorXd cx = VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p) {
      const int i = Pu.innerIndexPtr()[p];
      const double a = std::abs(Pu.valuePtr()[p] * D[i] * D[j]);
      cx[j] = std::max(cx[j], a);
      cx[i] = std::max(cx[i], a);
    }
  }
  const double mean_p = n ? cx.mean() : 0.0;
  const double q_norm = infNorm((D.array() * prob.q.array()).matrix());
  const double scale = std::max(mean_p, q_norm);
  c = scale < 1e-4 ? 1.0 : std::clamp(1.0 / scale, 1e-4, 1e4);
}

void QpSolver::Impl::applyScaling() {
  // Between pattern changes Ps, Acs, AcTs keep the patterns of Pu, Ac, AcT: only their values are written.
  if (!scaled_patterns_current) {
    Ps = Pu;
    Acs = Ac;
    AcTs = AcT;
    scaled_patterns_current = true;
  }
  for (int j = 0; j < n; ++j)
    for (int p = Pu.outerIndexPtr()[j]; p < Pu.outerIndexPtr()[j + 1]; ++p)
      Ps.valuePtr()[p] = Pu.valuePtr()[p] * (c * D[Pu.innerIndexPtr()[p]] * D[j]);
  for (int j = 0; j < n; ++j)
    for (int p = Ac.outerIndexPtr()[j]; p < Ac.outerIndexPtr()[j + 1]; ++p)
      Acs.valuePtr()[p] = Ac.valuePtr()[p] * (E[Ac.innerIndexPtr()[p]] * D[j]);
  for (int k = 0; k < mc; ++k)
    for (int p = AcT.outerIndexPtr()[k]; p < AcT.outerIndexPtr()[k + 1]; ++p)
      AcTs.valuePtr()[p] = AcT.valuePtr()[p] * (E[k] * D[AcT.innerIndexPtr()[p]]);
  qs = c * (D.array() * prob.q.array()).matrix();
  bs = (E.array() * b.array()).matrix();
}

}  // namespace ironflight::qp
