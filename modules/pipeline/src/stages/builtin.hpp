#pragma once
// Registration of the built-in stages: one function per file in stages/,
// called explicitly (static registrars would be dropped by the linker from a
// static library). Adapters of algorithm modules are compiled only when the
// module exists (GMNF_PIPELINE_HAVE_<MODULE>, set in CMakeLists.txt).
#include "gmnf/pipeline/stage.hpp"

namespace gmnf::stages {

void register_builtin_stages(StageRegistry& registry);

void register_readers_mesh(StageRegistry& registry);
void register_readers_cloud(StageRegistry& registry);
void register_writers_mesh(StageRegistry& registry);
void register_writers_cloud(StageRegistry& registry);
void register_writers_report(StageRegistry& registry);
void register_filters_noise(StageRegistry& registry);
void register_filters_evaluate(StageRegistry& registry);
void register_filters_generate(StageRegistry& registry);
void register_filters_normals(StageRegistry& registry);
void register_filters_triangulate(StageRegistry& registry);
void register_filters_guided(StageRegistry& registry);
void register_comparison_filters(StageRegistry& registry);
void register_writers_html(StageRegistry& registry);

}  // namespace gmnf::stages
