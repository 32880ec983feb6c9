#pragma once
/// The global normal solve shared by the guided filter's global scheme
/// (Zhang et al. 2015, Sec. 4, after Zheng et al. 2011, Sec. 4.2) and the
/// global bilateral normal filter (Zheng et al. 2011), as the authors'
/// reference implementation sets it up: with W the matrix of bilateral
/// weights w_ij (i's row over its neighbourhood), D the diagonal of the row
/// sums of W and M = I - D^-1 W, the filtered normals X (one row per face) solve
///   ((1 - lambda) M^T M + lambda I) X = lambda N,
/// N the current normals, lambda the smoothness; the rows of X are then
/// normalized. A row of W that sums to zero is left out of D^-1 W (its row of
/// M is that of I), as the reference does for the bilateral filter.
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/csr.hpp"

namespace gmnf {

/// How the symmetric positive definite system is solved.
enum class GlobalSolver {
  ConjugateGradient,  ///< Jacobi-preconditioned CG on the three columns at once, warm-started from N,
                      ///< M and M^T applied as sparse products (M^T M is never formed)
  Cholesky,           ///< Eigen's SimplicialLDLT of the assembled matrix (exact; more time and memory)
};

struct GlobalNormalParams {
  double smoothness = 0.01;  ///< lambda, in (0, 1]; the reference's default
  GlobalSolver solver = GlobalSolver::ConjugateGradient;
  double tolerance = 1e-6;    ///< CG: stop when |r_c| <= tolerance |b_c| for each column c (> 0); on the four
                              ///< reference meshes delta agrees with the exact solve to 1e-5 degrees
  int max_iterations = 2000;  ///< CG: most iterations (> 0); reaching it is not an error
};

/// Throws gmnf::Error naming the first invalid parameter.
void validate(const GlobalNormalParams& params);

struct GlobalNormalReport {
  int iterations = 0;            ///< CG iterations (0 for Cholesky)
  double relative_residual = 0;  ///< largest |r_c| / |b_c| at the end (CG), or of the Cholesky solution
};

/// Solves the system above. `weights` holds w_ij for every entry of
/// `neighborhoods` (the same order), each >= 0; `normals` one row of N per
/// face (unit or zero). `filtered` receives the normalized rows of X (a zero
/// row keeps the face's current normal). Uses OpenMP's current thread count;
/// the result does not depend on it. Throws gmnf::Error when the sizes do not
/// match or the factorization fails.
GlobalNormalReport solve_global_normals(const CsrLists& neighborhoods, const std::vector<double>& weights,
                                        const std::vector<Vec3>& normals, const GlobalNormalParams& params,
                                        std::vector<Vec3>& filtered);

/// "cg" / "cholesky".
std::string to_string(GlobalSolver solver);
GlobalSolver parse_global_solver(const std::string& name);  ///< throws gmnf::Error

}  // namespace gmnf
