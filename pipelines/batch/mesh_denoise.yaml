# The batch workflow's pipeline for mesh inputs (.obj .off .stl, and .ply files
# with faces): mesh -> guided filter -> mesh file, with the scan preset's
# guided-filter settings (config/scan.yaml: auto parameters, no-turnover update).
#   gmnf run pipelines/batch/mesh_denoise.yaml --set SCAN=mesh.obj --set OUT=folder
# Writes ${OUT}/mesh_denoised.ply.
description: mesh -> guided filter -> mesh file
include: ../../config/scan.yaml
pipeline:
  - type: readers.mesh
    filename: ${SCAN}
  - type: filters.guided
  - type: writers.mesh
    filename: ${OUT:-.}/mesh_denoised.ply
