# The batch workflow's pipeline for a scan whose ground-truth mesh is known
# (config key truth): pipelines/scan_denoise.yaml, then the triangulated and
# the denoised mesh are both evaluated against the truth by closest
# correspondence (the triangulation is not the truth's).
#   gmnf run pipelines/batch/scan_denoise_truth.yaml --set SCAN=scan.pcd --set TRUTH=mesh.ply --set OUT=folder
# Writes ${OUT}/scan_mesh.ply and ${OUT}/scan_denoised.ply; the metrics are in the run report.
description: scan -> normals -> mesh -> guided filter -> mesh file, both meshes evaluated against the truth
include: ../../config/scan.yaml
pipeline:
  - type: readers.mesh
    filename: ${TRUTH}
    tag: truth
  - type: readers.cloud
    filename: ${SCAN}
  - type: filters.normals
    normal_k: 20
    orientation: auto
  - type: filters.triangulate
    tag: mesh
  - type: writers.mesh
    filename: ${OUT:-.}/scan_mesh.ply
  - type: filters.guided
    inputs: mesh
    tag: denoised
  - type: writers.mesh
    filename: ${OUT:-.}/scan_denoised.ply
  - type: filters.evaluate
    inputs: [mesh, truth]
    correspondence: closest
    tag: unfiltered
  - type: filters.evaluate
    inputs: [denoised, truth]
    correspondence: closest
    tag: denoised_error
