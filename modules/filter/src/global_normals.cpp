#include "gmnf/filter/global_normals.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

#include "gmnf/core/error.hpp"

namespace gmnf {
namespace {

// Reductions run over fixed blocks of rows added in order, so that the
// result does not depend on the thread count.
constexpr long long kBlock = 2048;

// sum_i a_i * b_i per column, in fixed blocks.
Vec3 column_dots(const std::vector<Vec3>& a, const std::vector<Vec3>& b, std::vector<Vec3>& partial) {
  const long long n = static_cast<long long>(a.size());
  const long long blocks = (n + kBlock - 1) / kBlock;
  partial.assign(static_cast<std::size_t>(blocks), Vec3::Zero());
#pragma omp parallel for schedule(static)
  for (long long k = 0; k < blocks; ++k) {
    Vec3 s = Vec3::Zero();
    for (long long i = k * kBlock; i < std::min(n, (k + 1) * kBlock); ++i)
      s += a[static_cast<std::size_t>(i)].cwiseProduct(b[static_cast<std::size_t>(i)]);
    partial[static_cast<std::size_t>(k)] = s;
  }
  Vec3 total = Vec3::Zero();
  for (const Vec3& s : partial) total += s;
  return total;
}

// A = (1 - lambda) M^T M + lambda I with M = I - P, P = D^-1 W stored by rows
// (the neighbourhoods' CSR) and by columns (its transpose).
struct SystemOperator {
  const CsrLists* rows = nullptr;
  std::vector<double> p;               // P by rows
  std::vector<int> column_offsets{0};  // P by columns: rows and values
  std::vector<int> column_rows;
  std::vector<double> column_values;
  double lambda = 0.0;
  mutable std::vector<Vec3> mx;  // M x

  // out = A x, called inside a parallel region; with `dots`, also x . A x
  // per block of kBlock rows (dots must hold one entry per block).
  void apply_in_region(const std::vector<Vec3>& x, std::vector<Vec3>& out, std::vector<Vec3>* dots) const {
    const long long n = static_cast<long long>(x.size());
#pragma omp for schedule(static)
    for (long long i = 0; i < n; ++i) {
      const std::size_t is = static_cast<std::size_t>(i);
      Vec3 s = x[is];
      for (int e = rows->offsets[is]; e < rows->offsets[is + 1]; ++e)
        s -= p[static_cast<std::size_t>(e)] * x[static_cast<std::size_t>(rows->indices[static_cast<std::size_t>(e)])];
      mx[is] = s;
    }
    const long long blocks = (n + kBlock - 1) / kBlock;
#pragma omp for schedule(static)
    for (long long k = 0; k < blocks; ++k) {
      Vec3 dot = Vec3::Zero();
      for (long long j = k * kBlock; j < std::min(n, (k + 1) * kBlock); ++j) {
        const std::size_t js = static_cast<std::size_t>(j);
        Vec3 s = mx[js];
        for (int t = column_offsets[js]; t < column_offsets[js + 1]; ++t)
          s -= column_values[static_cast<std::size_t>(t)] *
               mx[static_cast<std::size_t>(column_rows[static_cast<std::size_t>(t)])];
        out[js] = (1.0 - lambda) * s + lambda * x[js];
        dot += x[js].cwiseProduct(out[js]);
      }
      if (dots) (*dots)[static_cast<std::size_t>(k)] = dot;
    }
  }

  // out = A x
  void apply(const std::vector<Vec3>& x, std::vector<Vec3>& out) const {
#pragma omp parallel
    apply_in_region(x, out, nullptr);
  }
};

Vec3 safe_divide(const Vec3& a, const Vec3& b) {
  Vec3 q;
  for (int c = 0; c < 3; ++c) q[c] = b[c] != 0.0 ? a[c] / b[c] : 0.0;
  return q;
}

// Jacobi-preconditioned CG on the three columns at once (one alpha and beta
// per column), warm-started from N. One iteration: p; A p (two passes) with
// p . A p; then x, r, z, r . z and r . r.
GlobalNormalReport conjugate_gradient(const SystemOperator& op, const std::vector<double>& inverse_diagonal,
                                      const std::vector<Vec3>& normals, const GlobalNormalParams& params,
                                      std::vector<Vec3>& x) {
  const std::size_t n = normals.size();
  const long long rows = static_cast<long long>(n);
  const long long blocks = (rows + kBlock - 1) / kBlock;
  const double lambda = params.smoothness;
  std::vector<Vec3> r(n), z(n), p(n, Vec3::Zero()), q(n), partial;
  std::vector<Vec3> partial_rz(static_cast<std::size_t>(blocks)), partial_rr(static_cast<std::size_t>(blocks));
  x = normals;  // warm start: X = N
  op.apply(x, q);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < rows; ++i) {
    const std::size_t is = static_cast<std::size_t>(i);
    r[is] = lambda * normals[is] - q[is];
    z[is] = inverse_diagonal[is] * r[is];
  }
  const Vec3 b_norm = (lambda * lambda * column_dots(normals, normals, partial)).cwiseSqrt();
  const Vec3 rz = column_dots(r, z, partial);
  GlobalNormalReport report;
  auto relative = [&](const Vec3& r_norm) {
    double worst = 0.0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, b_norm[c] > 0.0 ? r_norm[c] / b_norm[c] : r_norm[c]);
    return worst;
  };
  auto in_order = [](const std::vector<Vec3>& parts) {
    Vec3 total = Vec3::Zero();
    for (const Vec3& s : parts) total += s;
    return total;
  };
  report.relative_residual = relative(column_dots(r, r, partial).cwiseSqrt());
  partial.assign(static_cast<std::size_t>(blocks), Vec3::Zero());
  // The whole loop is one parallel region (four barriers per iteration):
  // every thread computes the same scalars from the same partial sums, added
  // in the same order, so all take the same decisions.
  const double first_residual = report.relative_residual;
#pragma omp parallel
  {
    Vec3 beta = Vec3::Zero(), rz_current = rz;  // p = z + beta p; p starts as z
    double residual = first_residual;
    int iterations = 0;
    while (residual > params.tolerance && iterations < params.max_iterations) {
#pragma omp for schedule(static)
      for (long long i = 0; i < rows; ++i) {
        const std::size_t is = static_cast<std::size_t>(i);
        p[is] = z[is] + beta.cwiseProduct(p[is]);
      }
      op.apply_in_region(p, q, &partial);  // partial: p . A p per block
      const Vec3 alpha = safe_divide(rz_current, in_order(partial));
#pragma omp for schedule(static)
      for (long long k = 0; k < blocks; ++k) {
        Vec3 sum_rz = Vec3::Zero(), sum_rr = Vec3::Zero();
        for (long long i = k * kBlock; i < std::min(rows, (k + 1) * kBlock); ++i) {
          const std::size_t is = static_cast<std::size_t>(i);
          x[is] += alpha.cwiseProduct(p[is]);
          r[is] -= alpha.cwiseProduct(q[is]);
          z[is] = inverse_diagonal[is] * r[is];
          sum_rz += r[is].cwiseProduct(z[is]);
          sum_rr += r[is].cwiseProduct(r[is]);
        }
        partial_rz[static_cast<std::size_t>(k)] = sum_rz;
        partial_rr[static_cast<std::size_t>(k)] = sum_rr;
      }
      const Vec3 rz_next = in_order(partial_rz);
      beta = safe_divide(rz_next, rz_current);
      rz_current = rz_next;
      ++iterations;
      residual = relative(in_order(partial_rr).cwiseSqrt());
    }
#pragma omp single
    {
      report.iterations = iterations;
      report.relative_residual = residual;
    }
  }
  return report;
}

GlobalNormalReport cholesky(const SystemOperator& op, const std::vector<Vec3>& normals, double lambda,
                            std::vector<Vec3>& x) {
  const std::size_t n = normals.size();
  const Eigen::Index size = static_cast<Eigen::Index>(n);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(n + op.p.size());
  for (std::size_t i = 0; i < n; ++i) {
    triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), 1.0);
    for (int e = op.rows->offsets[i]; e < op.rows->offsets[i + 1]; ++e)
      triplets.emplace_back(static_cast<int>(i), op.rows->indices[static_cast<std::size_t>(e)],
                            -op.p[static_cast<std::size_t>(e)]);
  }
  Eigen::SparseMatrix<double> m(size, size), identity(size, size);
  m.setFromTriplets(triplets.begin(), triplets.end());
  identity.setIdentity();
  const Eigen::SparseMatrix<double> a =
      (1.0 - lambda) * Eigen::SparseMatrix<double>(m.transpose() * m) + lambda * identity;
  Eigen::MatrixX3d b(size, 3);
  for (std::size_t i = 0; i < n; ++i) b.row(static_cast<Eigen::Index>(i)) = lambda * normals[i].transpose();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(a);
  if (solver.info() != Eigen::Success) throw Error("global normal solve: the sparse factorization failed");
  const Eigen::MatrixX3d solution = solver.solve(b);
  if (solver.info() != Eigen::Success) throw Error("global normal solve: the sparse solve failed");
  x.resize(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = solution.row(static_cast<Eigen::Index>(i)).transpose();
  GlobalNormalReport report;
  const Eigen::MatrixX3d residual = b - a * solution;
  for (int c = 0; c < 3; ++c) {
    const double bn = b.col(c).norm();
    report.relative_residual =
        std::max(report.relative_residual, bn > 0.0 ? residual.col(c).norm() / bn : residual.col(c).norm());
  }
  return report;
}

}  // namespace

void validate(const GlobalNormalParams& p) {
  if (!(p.smoothness > 0.0 && p.smoothness <= 1.0))
    throw Error("smoothness must lie in (0, 1], got " + std::to_string(p.smoothness));
  if (!(p.tolerance > 0.0) || !std::isfinite(p.tolerance))
    throw Error("tolerance must be a positive number, got " + std::to_string(p.tolerance));
  if (p.max_iterations <= 0) throw Error("max_iterations must be > 0, got " + std::to_string(p.max_iterations));
}

GlobalNormalReport solve_global_normals(const CsrLists& neighborhoods, const std::vector<double>& weights,
                                        const std::vector<Vec3>& normals, const GlobalNormalParams& params,
                                        std::vector<Vec3>& filtered) {
  validate(params);
  const std::size_t n = normals.size();
  if (neighborhoods.lists() != n || weights.size() != neighborhoods.indices.size())
    throw Error("solve_global_normals: neighbourhoods, weights and normals do not match");
  const long long rows = static_cast<long long>(n);
  SystemOperator op;
  op.rows = &neighborhoods;
  op.lambda = params.smoothness;
  op.mx.resize(n);
  op.p.resize(weights.size());
  // P = D^-1 W; a row summing to zero stays zero.
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < rows; ++i) {
    const std::size_t is = static_cast<std::size_t>(i);
    double sum = 0.0;
    for (int e = neighborhoods.offsets[is]; e < neighborhoods.offsets[is + 1]; ++e)
      sum += weights[static_cast<std::size_t>(e)];
    const double inverse = sum > 0.0 ? 1.0 / sum : 0.0;
    for (int e = neighborhoods.offsets[is]; e < neighborhoods.offsets[is + 1]; ++e)
      op.p[static_cast<std::size_t>(e)] = inverse * weights[static_cast<std::size_t>(e)];
  }
  // The transpose of P, each column's rows ascending.
  op.column_offsets.assign(n + 1, 0);
  for (int j : neighborhoods.indices) {
    if (j < 0 || static_cast<std::size_t>(j) >= n) throw Error("solve_global_normals: neighbour index out of range");
    ++op.column_offsets[static_cast<std::size_t>(j) + 1];
  }
  for (std::size_t j = 0; j < n; ++j) op.column_offsets[j + 1] += op.column_offsets[j];
  op.column_rows.resize(weights.size());
  op.column_values.resize(weights.size());
  {
    std::vector<int> cursor(op.column_offsets.begin(), op.column_offsets.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      for (int e = neighborhoods.offsets[i]; e < neighborhoods.offsets[i + 1]; ++e) {
        const std::size_t t = static_cast<std::size_t>(
            cursor[static_cast<std::size_t>(neighborhoods.indices[static_cast<std::size_t>(e)])]++);
        op.column_rows[t] = static_cast<int>(i);
        op.column_values[t] = op.p[static_cast<std::size_t>(e)];
      }
  }

  std::vector<Vec3> x;
  GlobalNormalReport report;
  if (params.solver == GlobalSolver::Cholesky) {
    report = cholesky(op, normals, params.smoothness, x);
  } else {
    // Jacobi preconditioner: diag(A)_j = (1 - lambda)(1 - 2 P_jj + sum_i P_ij^2) + lambda.
    std::vector<double> inverse_diagonal(n);
#pragma omp parallel for schedule(static)
    for (long long j = 0; j < rows; ++j) {
      const std::size_t js = static_cast<std::size_t>(j);
      double self = 0.0, squares = 0.0;
      for (int e = neighborhoods.offsets[js]; e < neighborhoods.offsets[js + 1]; ++e)
        if (neighborhoods.indices[static_cast<std::size_t>(e)] == static_cast<int>(j))
          self += op.p[static_cast<std::size_t>(e)];
      for (int t = op.column_offsets[js]; t < op.column_offsets[js + 1]; ++t)
        squares += op.column_values[static_cast<std::size_t>(t)] * op.column_values[static_cast<std::size_t>(t)];
      inverse_diagonal[js] = 1.0 / ((1.0 - params.smoothness) * (1.0 - 2.0 * self + squares) + params.smoothness);
    }
    report = conjugate_gradient(op, inverse_diagonal, normals, params, x);
  }
  filtered.resize(n);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < rows; ++i) {
    const std::size_t is = static_cast<std::size_t>(i);
    const double length = x[is].norm();
    filtered[is] = length > 0.0 ? Vec3(x[is] / length) : normals[is];
  }
  return report;
}

std::string to_string(GlobalSolver solver) {
  return solver == GlobalSolver::Cholesky ? "cholesky" : "cg";
}

GlobalSolver parse_global_solver(const std::string& name) {
  if (name == "cg") return GlobalSolver::ConjugateGradient;
  if (name == "cholesky") return GlobalSolver::Cholesky;
  throw Error("unknown solver '" + name + "' (expected cg or cholesky)");
}

}  // namespace gmnf
