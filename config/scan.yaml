# Preset for real scans: meshes from greedy projection have open boundaries and
# small spurious components, so tiny components are dropped; moderate
# filtering; the flip-safe vertex update (no face of a greedy-projection mesh
# turns over during a vertex update). Boundary vertices are not fixed (that
# leaves their noise in place) but held: they move no further than 90 % of
# the interior vertices do (limit_boundary_drift), so they cannot drift off.
# Use with `include: scan`.
filters.triangulate:
  normal_k: 20
  orientation: auto
  min_component_faces: 20
filters.guided:
  normal_iterations: 10
  vertex_iterations: 10
  sigma_r: 0.35
  vertex_update: flip-safe
  limit_boundary_drift: true
