#pragma once
/// Parameters of the guided filter chosen from the noisy mesh alone (no
/// ground truth): `gmnf denoise --auto`, `filters.guided` `auto: true`.
///
/// Two choices matter: the range kernel sigma_r (narrow for piecewise-flat
/// CAD shapes, wide for smooth and organic ones) and the number of normal
/// iterations (about 5 for detailed organic shapes, 75 and more for CAD). A
/// wrong choice costs degrees either way (docs/auto_parameters.md has the
/// measurements).
///
/// The default method, AutoMethod::Recorrupted, measures them on the input
/// with the recorrupted-to-recorrupted principle (Pang, Zheng, Quan, Ji,
/// "Recorrupted-to-Recorrupted: Unsupervised Deep Learning for Image
/// Denoising", CVPR 2021, Sec. 3): with y = x + e the noisy input and z
/// fresh Gaussian noise of e's strength, y1 = y + z and y2 = y - z carry
/// noises that are uncorrelated (independent when e is Gaussian), so for a
/// denoiser f the expected |f(y1) - y2|^2 is the expected |f(y1) - x|^2 plus
/// a constant. Ranking the candidates by |f(y1) - y2|^2 ranks them by their
/// error against the unknown clean positions. Here e and z are taken along
/// the vertex normals and so is the error measured. The strength of z is the
/// noise RMS estimated from the input (AutoParameters::noise_rms). Each
/// candidate sigma_r is one filter run on y1 scored after every iteration,
/// so every count is tried in the same run.
///
/// The score measures positions. On triangulated scans of CAD shapes the
/// filter keeps lowering the normal error for many iterations after the
/// positions stop improving (faces that straddle a crease straighten as
/// their vertices slide onto it), so when the narrowest candidate sigma_r
/// wins, the most iterations are run (AutoRules::max_normal_iterations), not
/// the probe's count. The narrowest sigma_r is also chosen when its probe
/// still improves at its last iteration and a wider kernel scores worse: a
/// piecewise-flat shape keeps improving under a narrow kernel and a wide one
/// rounds its creases, while a smooth shape scores better under every wider
/// kernel (AutoRules::sigma_r_candidates). Until 2026-12-25 the whiteness
/// test (residual_whiteness.hpp) set the narrow kernel's count; of the 16 CAD
/// inputs measured where it stopped before 75, it stopped too early on 13
/// (docs/auto_parameters.md). AutoMethod::Whiteness is that test alone, with
/// AutoRules::sigma_r (cheaper: no probe runs).
#include <cstdint>
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/filter/guided_filter.hpp"

namespace gmnf {

/// How choose_parameters() chooses.
enum class AutoMethod {
  Recorrupted,  ///< probe runs on a recorrupted copy pick sigma_r and the count (see above)
  Whiteness,    ///< sigma_r fixed (AutoRules::sigma_r), the whiteness test stops the count
};

/// Rules of choose_parameters(), with their defaults.
struct AutoRules {
  AutoMethod method = AutoMethod::Recorrupted;
  int max_normal_iterations = 75;  ///< upper bound of the count (>= 0; 0: no iterations, nothing probed)
  /// Recorrupted: above this residual correlation (AutoParameters::
  /// residual_correlation), where the residuals' correlation 2 to 6 rings
  /// apart (residual_profile, measured on every input with noise) falls to
  /// zero within them, the input's noise spans several edges, and the
  /// recorrupting noise is averaged with the neighbours to match
  /// (recorruption_passes; negative_correlation and below_white_correlation
  /// are the other two tests that lead there): noise
  /// independent per vertex made the probes stop after 1 or 2 iterations on
  /// the shared noisy meshes Loop-subdivided once (correlation 0.47 to 0.53)
  /// and twice (0.84 to 0.86). Where it stays positive, the correlation is the
  /// shape's (a smooth surface with little noise: the same meshes without
  /// noise, 0.73 to 0.96, still 0.13 to 0.66 six rings apart) and nothing
  /// changes. Below it (every input with noise independent per vertex
  /// measured: at most 0.40) this test does not apply (docs/auto_parameters.md).
  double correlated_residual = 0.3;
  /// Recorrupted: the residuals count as decorrelated (noise, not shape) when
  /// their correlation 4, 5 or 6 rings apart falls below this fraction of
  /// their correlation between neighbours.
  double decorrelated_fraction = 0.15;
  /// Recorrupted: whatever the correlation between neighbours, the noise is
  /// taken to span a ring or more, and the recorrupting noise is matched to
  /// it as above (averaged 0, 1, 2, 4, ... times), when the residuals
  /// correlate negatively 2 to 6 rings apart: below -max(this, 2 /
  /// sqrt(pairs)). The residual is a one-ring Laplacian of the noise: noise
  /// independent per vertex correlates negatively between neighbours and
  /// positively two rings apart, a shape's curvature positively out to its
  /// extent; noise averaged over a ring or two (`gmnf noise --spread 1`, 2)
  /// turns negative two or three rings apart, where its correlation between
  /// neighbours (-0.08 to 0.19 measured) is below correlated_residual.
  /// Two rings apart, 108 inputs with noise independent per vertex measured
  /// +0.016 or more, 22 with noise averaged once or twice (noise 0.3, 0.5)
  /// -0.027 or less (docs/auto_parameters.md).
  double negative_correlation = 0.01;
  /// Recorrupted: the same when the residuals' correlation two rings apart
  /// is more than this (or 3 / sqrt(pairs), if larger) below that of white
  /// recorrupting noise on the same mesh (a shape only raises it): 0.024
  /// below at most on the 108 inputs with noise independent per vertex
  /// measured, 0.034 or more below on the 26 with noise averaged once or
  /// twice (noise 0.3, 0.5), among them shared originals whose irregular
  /// triangulation keeps the correlation itself near zero.
  double below_white_correlation = 0.03;
  /// Recorrupted: the sigma_r tried, in ascending order. When the first (the
  /// narrowest) still improves at its probe's last iteration, the others are
  /// tried (the widest first, then ascending) until one scores worse than
  /// it, which keeps it (a piecewise-flat
  /// shape: a wide kernel rounds its features off, a narrow one keeps
  /// improving it); a smooth shape scores better under every wider kernel,
  /// and the lowest score is chosen. Otherwise they are tried until one
  /// scores worse than the one before (one minimum over sigma_r).
  std::vector<double> sigma_r_candidates = {0.2, 0.35, 0.5, 0.6};
  /// Recorrupted: a probe stops once this many iterations in a row have not
  /// scored lower than its best (organic shapes, best at about 5 to 10, stop
  /// after 10 to 15). Over 181 probes of 68 inputs (docs/auto_parameters.md)
  /// the scores fell at every iteration up to the best in 172, and waited at
  /// most 2 iterations for a new best; the rule before (2 x the best count
  /// + 5) ran 23 % more probe iterations for the same choices.
  int probe_patience = 5;
  /// Recorrupted: a probe runs at most this many iterations. When its score
  /// is still falling at the last one, its best count is taken to be
  /// max_normal_iterations (smooth shapes want many iterations of a wide
  /// kernel; CAD shapes, which get max_normal_iterations of the narrow one,
  /// are told apart from the others well before).
  int max_probe_iterations = 30;
  /// Recorrupted: of the recorrupting noise (its stream is salted, so that
  /// it never repeats the noise add_noise() draws with the same seed).
  std::uint64_t seed = 1;
  /// Recorrupted: meshes with more faces are probed on a sample of this many
  /// (at least 2,500): up to 16 compact pieces of at least 2,500 faces (runs
  /// of the Morton order of the face centroids) spread over the mesh, scored
  /// away from their cut (two rings); 0: always the whole mesh. Bounds the
  /// probes' cost on large meshes.
  std::size_t probe_faces = 50000;
  /// Whiteness (and Recorrupted when no noise is measured): sigma_r of the
  /// run the whiteness test stops; narrow, so that creases stay sharp over
  /// many iterations.
  double sigma_r = 0.2;
  /// Whiteness (and Recorrupted when no noise is measured): the sign
  /// correlation at which the residual counts as white. Slightly above 0:
  /// creases on CAD shapes keep a small positive correlation (vertices
  /// sliding onto them) long before the filter stops helping there.
  double white_threshold = 0.04;
  /// Value correlation at which the residual counts as white: 0, the
  /// crossing itself. It holds the test back under impulsive noise, where the
  /// sign correlation turns positive early (residual_whiteness.hpp).
  double white_value_threshold = 0.0;
};

/// One probe run of AutoMethod::Recorrupted: the filter with one sigma_r on
/// the recorrupted input y1, scored after every iteration.
struct RecorruptionProbe {
  double sigma_r = 0.0;
  /// Per iteration (index 0: after the first): mean over vertices of
  /// (m_v . (f(y1)_v - y2_v))^2 / s^2, m_v the input's vertex normal and s
  /// the recorrupting noise's sigma. Its expectation is 2 (the two noises)
  /// plus the error against the clean positions in units of s^2.
  std::vector<double> scores;
  int best_iterations = 0;  ///< the count with the lowest score
  double best_score = 0.0;
  /// The lowest score was the probe's last iteration (the lower of
  /// AutoRules::max_probe_iterations and max_normal_iterations).
  bool still_falling = false;
};

/// What choose_parameters() measured on the input and chose.
struct AutoParameters {
  GuidedFilterParams params;             ///< the parameters to filter with
  AutoMethod method = AutoMethod::Recorrupted;
  double mean_edge_length = 0.0;         ///< of the input
  double noise_estimate = 0.0;           ///< robust noise sigma along the normals, in mean edge lengths
  /// Noise RMS along the normals, in mean edge lengths: the root mean square,
  /// over interior vertices v with k_v neighbours, of d_v^2 / (1 + 1 / k_v),
  /// d_v the distance of v from the plane through its neighbours' centroid
  /// normal to its vertex normal (the centroid carries 1 / k_v of the noise
  /// variance). Unlike the median it counts impulsive noise in full. It is
  /// the recorrupting noise's sigma.
  double noise_rms = 0.0;
  double boundary_vertex_fraction = 0.0; ///< vertices on open boundaries / all vertices
  /// Correlation of the residuals of noise_rms (signed) between edge
  /// neighbours: about -0.1 to -0.2 for noise independent per vertex, up to
  /// about +0.4 on the low-noise inputs measured, +0.5 and more where the
  /// noise spans several edges (AutoRules::correlated_residual).
  double residual_correlation = 0.0;
  /// Recorrupted, with noise measured: the correlation of the same residuals
  /// between vertices d = 1 .. 6 rings apart (index d - 1), from an even
  /// sample of about 4,000 vertices; empty otherwise.
  std::vector<double> residual_profile;
  /// Recorrupted: how many times the recorrupting noise was averaged with
  /// the neighbours (0: not, noise independent per vertex).
  int recorruption_passes = 0;
  std::vector<RecorruptionProbe> probes; ///< Recorrupted: in the order run (see sigma_r_candidates)
  std::size_t probe_faces = 0;           ///< Recorrupted: faces of the mesh the probes ran on
  std::size_t probe_scored_vertices = 0; ///< Recorrupted: vertices their scores averaged over
  /// The count comes from the whiteness test (AutoMethod::Whiteness, or no
  /// noise measured), not from the probes.
  bool count_by_whiteness = false;
  double choose_seconds = 0.0;           ///< the whole call, probes included
  std::string reason;                    ///< one line per choice
};

/// Measures the mesh given by `positions` and `triangles` and returns the
/// parameters for it:
/// - Recorrupted: sigma_r is the candidate whose probe scored lowest, or the
///   narrowest when its probe was still falling at its last iteration and a
///   wider candidate scored worse than it; the count is that probe's best
///   count (max_normal_iterations when it was still falling), or, when the
///   narrowest of several candidates is chosen (and the recorrupting noise
///   is independent per vertex), rules.max_normal_iterations (with a single
///   candidate, its probe's count);
/// - Whiteness: sigma_r is rules.sigma_r and the count up to
///   rules.max_normal_iterations with stop_when_residual_white (thresholds
///   rules.white_threshold and rules.white_value_threshold);
/// - vertex update: no-turnover (docs/auto_parameters.md: against flip-safe
///   on 99 inputs, delta lower on 53 and higher on 5; flip-safe lowered it
///   against the paper's update on 4 of 4 scan rows tried, by 0.1 to 0.34
///   degrees);
/// - everything else as in `base` (the probes run with it too).
/// The probes cost filter runs: up to one per candidate sigma_r, each of up
/// to max_probe_iterations (fewer on organic shapes, see probe_patience), on
/// the mesh or its sample (probe_faces). With max_normal_iterations 0
/// nothing is probed and the count is 0.
/// The noise estimate is 1.4826 x the median, over interior vertices, of the
/// distance of the vertex from the plane through its one-ring neighbours'
/// centroid, normal to the area-weighted vertex normal. It is reported with the
/// other measurements but does not decide anything (the probes' noise is
/// AutoParameters::noise_rms, which counts impulsive noise in full).
/// Throws gmnf::Error for a mesh without faces or with non-finite positions.
AutoParameters choose_parameters(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                 const GuidedFilterParams& base = {}, const AutoRules& rules = {});

/// "sigma_r: best score at best count" for each probe, comma-separated, in
/// the order run (the reason and the pipeline summary show it).
std::string probes_text(const std::vector<RecorruptionProbe>& probes);

/// Names used by the CLI and pipelines: "recorrupted", "whiteness".
std::string to_string(AutoMethod method);
AutoMethod parse_auto_method(const std::string& name);  ///< throws gmnf::Error

}  // namespace gmnf
