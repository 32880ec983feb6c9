# Preset for real scans: meshes from greedy projection have open boundaries and
# small spurious components, so boundary vertices stay in place and tiny
# components are dropped; moderate filtering; the flip-safe vertex update (no
# face of a greedy-projection mesh turns over during a vertex update).
# Use with `include: scan`.
filters.triangulate:
  normal_k: 20
  orientation: auto
  min_component_faces: 20
filters.guided:
  normal_iterations: 10
  vertex_iterations: 10
  sigma_r: 0.35
  fix_boundary: true
  vertex_update: flip-safe
