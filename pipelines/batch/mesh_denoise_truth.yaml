# The batch workflow's pipeline for a mesh whose ground truth is known (config
# key truth): pipelines/batch/mesh_denoise.yaml, then the input and the
# denoised mesh are both evaluated against the truth (automatic
# correspondence: by index when the connectivity matches, else closest).
#   gmnf run pipelines/batch/mesh_denoise_truth.yaml --set SCAN=noisy.obj --set TRUTH=original.obj --set OUT=folder
# Writes ${OUT}/mesh_denoised.ply; the metrics are in the run report.
description: mesh -> guided filter -> mesh file, both meshes evaluated against the truth
include: ../../config/scan.yaml
pipeline:
  - type: readers.mesh
    filename: ${TRUTH}
    tag: truth
  - type: readers.mesh
    filename: ${SCAN}
    tag: input
  - type: filters.guided
    inputs: input
    tag: denoised
  - type: writers.mesh
    filename: ${OUT:-.}/mesh_denoised.ply
  - type: filters.evaluate
    inputs: [input, truth]
    tag: unfiltered
  - type: filters.evaluate
    inputs: [denoised, truth]
    tag: denoised_error
