#include "stages/builtin.hpp"

namespace gmnf::stages {

void register_builtin_stages(StageRegistry& registry) {
  register_readers_mesh(registry);
  register_readers_cloud(registry);
  register_writers_mesh(registry);
  register_writers_cloud(registry);
  register_writers_report(registry);
#ifdef GMNF_PIPELINE_HAVE_NOISE
  register_filters_noise(registry);
#endif
#ifdef GMNF_PIPELINE_HAVE_METRICS
  register_filters_evaluate(registry);
#endif
#ifdef GMNF_PIPELINE_HAVE_GENERATE
  register_filters_generate(registry);
#endif
#ifdef GMNF_PIPELINE_HAVE_TRIANGULATE
  register_filters_normals(registry);
  register_filters_triangulate(registry);
#endif
#ifdef GMNF_PIPELINE_HAVE_FILTER
  register_filters_guided(registry);
#endif
#ifdef GMNF_PIPELINE_HAVE_HTML
  register_writers_html(registry);
#endif
#ifdef GMNF_PIPELINE_HAVE_COMPARISON
  register_comparison_filters(registry);
#endif
}

}  // namespace gmnf::stages
