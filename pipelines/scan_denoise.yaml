# A real scan -> normals -> mesh -> denoise -> write.
#   gmnf run pipelines/scan_denoise.yaml --set SCAN=my_scan.pcd --set OUT=results
# SCAN defaults to the project's own sample scan; the mesh goes to
# ${OUT}/scan_denoised.ply (default: the current folder).
description: point-cloud scan -> normals -> triangulated mesh -> guided filter -> mesh file
include: scan            # config/scan.yaml: auto parameters, no-turnover update, tiny components dropped
pipeline:
  - type: readers.cloud
    filename: ${SCAN:-samples/fandisk_like_scan.pcd}
  - type: filters.normals  # oriented normals (viewpoint of the PCD, else MST); filters.triangulate uses them
    normal_k: 20
    orientation: auto
  - type: filters.triangulate
    tag: mesh
  - type: writers.mesh
    filename: ${OUT:-.}/scan_mesh.ply
  - type: filters.guided
    inputs: mesh
  - type: writers.mesh
    filename: ${OUT:-.}/scan_denoised.ply
