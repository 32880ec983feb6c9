# The scan benchmark, one row of it: a simulated scan of an original mesh,
# triangulated with the defaults, then every denoiser at its defaults, each
# evaluated against the original by closest correspondence (the triangulation
# is not the original's). The noise-free scan's triangulation is the floor.
# scripts/bench-scan runs it over every original, scan kind and noise level,
# adds the guided filter's best of a sweep (gmnf compare) and prints one table.
#   gmnf run pipelines/scan_benchmark.yaml [--set MESH=original.obj] [--set KIND=viewpoint]
#       [--set NOISE=0.002] [--set SEED=1] [--set POINTS=20000] [--set OUT=folder] [--set NAME=row]
# Writes ${OUT}/${NAME}.csv (one row per method), ${OUT}/${NAME}_scan.ply (the
# noisy scan's mesh, for sweeps) and overwrites them on every run.
description: simulated scan -> triangulate -> every denoiser -> closest-correspondence metrics
pipeline:
  - type: readers.mesh
    filename: ${MESH:-../shared/data/meshes/Fandisk0.3/Original.obj}
    tag: truth

  - type: filters.scan              # the floor: the same scan without noise
    inputs: truth
    points: ${POINTS:-20000}
    kind: ${KIND:-uniform}
    noise: 0
    seed: ${SEED:-1}
  - type: filters.triangulate
    tag: floor_mesh
  - type: filters.evaluate
    inputs: [floor_mesh, truth]
    correspondence: closest
    tag: floor

  - type: filters.scan
    inputs: truth
    points: ${POINTS:-20000}
    kind: ${KIND:-uniform}
    noise: ${NOISE:-0.001}          # sigma / bounding-box diagonal
    seed: ${SEED:-1}
  - type: filters.triangulate
    tag: scan_mesh
  - type: writers.mesh
    inputs: scan_mesh
    filename: ${OUT:-.}/${NAME:-scan_benchmark}_scan.ply
    overwrite: true
  - type: filters.evaluate
    inputs: [scan_mesh, truth]
    correspondence: closest
    tag: unfiltered

  - type: filters.guided
    inputs: scan_mesh
    tag: guided_mesh
  - type: filters.evaluate
    inputs: [guided_mesh, truth]
    correspondence: closest
    tag: guided

  - type: filters.guided            # auto: parameters from the mesh alone, as config/scan.yaml runs it
    inputs: scan_mesh
    tag: guided_auto_mesh
    auto: true
  - type: filters.evaluate
    inputs: [guided_auto_mesh, truth]
    correspondence: closest
    tag: guided_auto

  - type: filters.guided            # auto with the boundary limit (opt-in where D_max matters)
    inputs: scan_mesh
    tag: guided_auto_limited_mesh
    auto: true
    limit_boundary_drift: true
    vertex_update: no-turnover
  - type: filters.evaluate
    inputs: [guided_auto_limited_mesh, truth]
    correspondence: closest
    tag: guided_auto_limited

  - type: filters.bilateral_normal
    inputs: scan_mesh
    tag: bilateral_normal_mesh
  - type: filters.evaluate
    inputs: [bilateral_normal_mesh, truth]
    correspondence: closest
    tag: bilateral_normal

  - type: filters.bilateral_normal_global
    inputs: scan_mesh
    tag: bilateral_normal_global_mesh
  - type: filters.evaluate
    inputs: [bilateral_normal_global_mesh, truth]
    correspondence: closest
    tag: bilateral_normal_global

  - type: filters.sun07
    inputs: scan_mesh
    tag: sun07_mesh
  - type: filters.evaluate
    inputs: [sun07_mesh, truth]
    correspondence: closest
    tag: sun07

  - type: filters.fleishman03
    inputs: scan_mesh
    tag: fleishman03_mesh
  - type: filters.evaluate
    inputs: [fleishman03_mesh, truth]
    correspondence: closest
    tag: fleishman03

  - type: filters.jones03
    inputs: scan_mesh
    tag: jones03_mesh
  - type: filters.evaluate
    inputs: [jones03_mesh, truth]
    correspondence: closest
    tag: jones03

  - type: filters.l0
    inputs: scan_mesh
    tag: l0_mesh
  - type: filters.evaluate
    inputs: [l0_mesh, truth]
    correspondence: closest
    tag: l0

  - type: writers.report
    inputs: [floor, unfiltered, guided, guided_auto, guided_auto_limited, bilateral_normal, bilateral_normal_global, sun07, fleishman03, jones03, l0]
    filename: ${OUT:-.}/${NAME:-scan_benchmark}.csv
    overwrite: true
