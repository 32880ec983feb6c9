# YAML pipelines: parsing, validation, the stage registry, execution, run reports.
# Each stage is a thin adapter in src/stages/<stage>.cpp; adapters of algorithm
# modules are compiled only when that module exists (configured before this one).
set(GMNF_PIPELINE_SOURCES
  src/stage.cpp src/parse.cpp src/validate.cpp src/run.cpp src/metrics_table.cpp
  src/stages/builtin.cpp src/stages/readers_mesh.cpp src/stages/readers_cloud.cpp
  src/stages/writers_mesh.cpp src/stages/writers_cloud.cpp src/stages/writers_report.cpp)
set(GMNF_PIPELINE_DEPENDS gmnf::core gmnf::io nlohmann_json::nlohmann_json)
set(GMNF_PIPELINE_DEFINITIONS)

macro(gmnf_pipeline_adapter module definition)
  if(TARGET gmnf_${module})
    list(APPEND GMNF_PIPELINE_SOURCES ${ARGN})
    list(APPEND GMNF_PIPELINE_DEPENDS gmnf_${module})
    list(APPEND GMNF_PIPELINE_DEFINITIONS ${definition})
  endif()
endmacro()

gmnf_pipeline_adapter(noise GMNF_PIPELINE_HAVE_NOISE src/stages/filters_noise.cpp)
gmnf_pipeline_adapter(metrics GMNF_PIPELINE_HAVE_METRICS src/stages/filters_evaluate.cpp)
gmnf_pipeline_adapter(generate GMNF_PIPELINE_HAVE_GENERATE src/stages/filters_generate.cpp)
gmnf_pipeline_adapter(triangulate GMNF_PIPELINE_HAVE_TRIANGULATE src/stages/filters_triangulate.cpp
  src/stages/filters_normals.cpp)
gmnf_pipeline_adapter(filter GMNF_PIPELINE_HAVE_FILTER src/stages/filters_guided.cpp)
if(EXISTS ${PROJECT_SOURCE_DIR}/modules/filter/include/gmnf/filter/denoise.hpp)
  gmnf_pipeline_adapter(filter GMNF_PIPELINE_HAVE_COMPARISON src/stages/comparison.cpp)
endif()
if(TARGET gmnf_metrics)  # the HTML report colours errors as filters.evaluate does
  gmnf_pipeline_adapter(render GMNF_PIPELINE_HAVE_HTML src/html_report.cpp src/stages/writers_html.cpp)
endif()
list(REMOVE_DUPLICATES GMNF_PIPELINE_DEPENDS)

gmnf_module(NAME pipeline
  SOURCES ${GMNF_PIPELINE_SOURCES}
  DEPENDS ${GMNF_PIPELINE_DEPENDS}
  PRIVATE_DEPENDS yaml-cpp gmnf_flann OpenMP::OpenMP_CXX)
target_include_directories(gmnf_pipeline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(gmnf_pipeline PRIVATE ${GMNF_PIPELINE_DEFINITIONS}
  GMNF_YAML_CPP_VERSION="${yaml-cpp_VERSION}" GMNF_PCL_VERSION="${PCL_VERSION}")

# The embedding example of the README, built with the library so that it cannot rot.
add_executable(gmnf_embed_example examples/embed.cpp)
target_link_libraries(gmnf_embed_example PRIVATE gmnf_pipeline)
gmnf_apply_options(gmnf_embed_example)
set_target_properties(gmnf_embed_example PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
