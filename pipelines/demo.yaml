# The README's demo: needs no downloaded data and runs in seconds.
#   gmnf run pipelines/demo.yaml [--set OUT=folder]
# The sample scan samples/fandisk_like_scan.pcd (a simulated viewpoint scan of
# a generated fandisk-like solid, made by samples/regenerate) is triangulated;
# that mesh is the ground truth. Gaussian noise is added, the guided filter
# denoises it, and the noisy and the denoised mesh are compared with the truth. Written to ${OUT}
# (default: the current folder): the denoised mesh, the mesh coloured by its
# normal error, the metrics, and demo_report.html (one self-contained page:
# renders, error histograms, the filter's convergence, timings, provenance).
# Demo outputs are replaced on every run.
description: scan -> triangulate -> noise -> guided filter -> evaluate
pipeline:
  - type: readers.cloud
    filename: ${GMNF_DATA:-.}/samples/fandisk_like_scan.pcd   # GMNF_DATA: set by an installed gmnf run
  - type: filters.triangulate
    tag: truth
  - type: filters.noise
    kind: gaussian
    level: 0.3          # sigma_E: 0.3 x mean edge length
    seed: 2
    tag: noisy
  - type: filters.guided
    tag: denoised
  - type: filters.evaluate       # the noisy mesh against the truth, for comparison
    inputs: [noisy, truth]
    tag: noisy_error
  - type: filters.evaluate
    inputs: [denoised, truth]
    tag: denoised_error
  - type: writers.mesh
    inputs: denoised
    filename: ${OUT:-.}/demo_denoised.ply
    overwrite: true
  - type: writers.mesh
    inputs: denoised_error
    filename: ${OUT:-.}/demo_error.ply
    overwrite: true
  - type: writers.report
    inputs: [noisy_error, denoised_error]
    filename: ${OUT:-.}/demo_metrics.json
    overwrite: true
  - type: writers.html            # reports on every stage before it
    filename: ${OUT:-.}/demo_report.html
    overwrite: true
