# Preset for real scans: meshes from greedy projection have open boundaries and
# small spurious components, so tiny components are dropped. The guided filter
# chooses sigma_r and its iteration count from the mesh (auto: probe runs on
# the input with extra noise, and for CAD-like scans iterating until what it
# removed looks like noise; docs/auto_parameters.md) and uses the
# no-turnover vertex update (no face of a greedy-projection mesh turns over
# during a vertex update; `flip-safe` also keeps every face within 60 degrees
# of its filtered normal, and costs delta).
# Boundary vertices are neither fixed nor held. limit_boundary_drift: true
# holds them within 90 % of the interior's displacement, which halves D_max on
# low-noise scans but costs delta: on the scan benchmark D_max stays at or
# below the unfiltered mesh's on 19 of 36 rows with it and 10 without
# (README, "Scan benchmark"). Add it where the largest distance matters more
# than the normals.
# Use with `include: scan`.
filters.triangulate:
  normal_k: 20
  orientation: auto
  min_component_faces: 20
filters.guided:
  auto: true
  vertex_update: no-turnover
