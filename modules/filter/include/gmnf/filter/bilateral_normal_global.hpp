#pragma once
/// Bilateral normal filtering, global scheme (Zheng, Fu, Au, Tai, "Bilateral
/// normal filtering for mesh denoising", IEEE TVCG 2011, Sec. 4.2 / [ZFAT11]).
///
/// bilateral_normal_global is the scheme as the authors' reference
/// implementation (the one distributed with Zhang et al. 2015) has it: one
/// solve of the system of global_normals.hpp,
///   ((1 - lambda) M^T M + lambda I) X = lambda N,  M = I - D^-1 W,
///   w_ij = A_j W_c(|c_i - c_j|) W_s(|n_i - n_j|),  j in N(i) (f_i itself excluded),
///   W_c(x) = exp(-x^2 / (2 sigma_c^2)),  W_s(x) = exp(-x^2 / (2 sigma_s^2)),
/// N and n the normals of the input mesh, then the vertex update of Eq. 6 of
/// Zhang et al. 2015 with boundary vertices fixed. The local scheme of ZFAT11
/// is guided_filter with Guidance::Self.
///
/// bilateral_normal_global_zheng is gmnf's earlier reading of ZFAT11's
/// energy (see the README): the weights frozen at the current normals,
///   E(n) = (1 - lambda) sum_i A_i |n_i - n~_i|^2
///        + lambda sum_i sum_{j in N_e(i)} A_i W_c W_s(|n~_i - n~_j|) |n_i - n_j|^2,
/// N_e(i) the faces sharing an edge with f_i; dE/dn = 0 gives
///   ((1 - lambda) A + lambda L_w) n = (1 - lambda) A n~
/// (A the diagonal of face areas, L_w the weighted face-graph Laplacian),
/// solved with a sparse LDLT factorization, normalized, followed by Eq. 6;
/// repeated `iterations` times with the weights re-estimated.
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/filter/denoise_report.hpp"
#include "gmnf/filter/global_normals.hpp"
#include "gmnf/filter/thresholded_normal_filter.hpp"

namespace gmnf {

/// Defaults are those of the reference implementation.
struct BilateralNormalGlobalParams {
  double smoothness = 0.01;    ///< lambda, in (0, 1]
  double sigma_c_scale = 1.0;  ///< spatial sigma_c in mean distances between edge-adjacent centroids (> 0)
  double sigma_s = 0.35;       ///< range sigma_s on |n_i - n_j| (> 0)
  FaceRing neighborhood = FaceRing::Vertex;  ///< N(i): faces sharing a vertex (default) or an edge with f_i
  int vertex_iterations = 10;                ///< steps of Eq. 6 after the solve (>= 0)
  bool fix_boundary = true;                  ///< keep boundary vertices in place (the reference does)
  GlobalSolver solver = GlobalSolver::ConjugateGradient;
  int threads = 0;  ///< OpenMP threads; 0: OpenMP's default
};

/// Throws gmnf::Error naming the first invalid parameter.
void validate(const BilateralNormalGlobalParams& params);

/// Denoises `positions` in place (the triangles stay). Throws gmnf::Error for
/// invalid parameters, a mesh without faces or edge-adjacent faces, or
/// non-finite positions.
DenoiseReport bilateral_normal_global(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                      const BilateralNormalGlobalParams& params = {});

struct BilateralNormalZhengParams {
  double lambda = 0.6;          ///< weight of the smoothness term, in (0, 1)
  double sigma_c_scale = 1.0;   ///< spatial sigma_c in mean distances between edge-adjacent centroids (> 0)
  double sigma_s = 0.35;        ///< range sigma_s on |n~_i - n~_j| (> 0)
  int iterations = 20;          ///< solves; the weights are re-estimated from the mesh before each (>= 0)
  int vertex_iterations = 10;   ///< steps of Eq. 6 after each solve (>= 0)
  bool fix_boundary = false;    ///< keep boundary vertices in place
  int threads = 0;              ///< OpenMP threads; 0: OpenMP's default
};

/// Throws gmnf::Error naming the first invalid parameter.
void validate(const BilateralNormalZhengParams& params);

/// Denoises `positions` in place (the triangles stay). Throws gmnf::Error for
/// invalid parameters, a mesh without faces or edge-adjacent faces, non-finite
/// positions, or a system the factorization cannot solve.
DenoiseReport bilateral_normal_global_zheng(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                            const BilateralNormalZhengParams& params = {});

}  // namespace gmnf
