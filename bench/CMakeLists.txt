find_package(benchmark REQUIRED)

add_library(opticap_bench_support STATIC baseline_ratio.cc)
target_link_libraries(opticap_bench_support PUBLIC benchmark::benchmark)

# Synthetic takes (centroids per frame and camera) for the reconstruction benches.
add_library(opticap_bench_takes STATIC synthetic_takes.cc)
target_link_libraries(opticap_bench_takes PUBLIC opticap::synthetic)

function(opticap_add_bench name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE opticap_bench_support ${ARGN})
  target_compile_definitions(${name} PRIVATE OPTICAP_SHARED_DATA_DIR="${OPTICAP_SHARED_DATA_DIR}")
endfunction()

opticap_add_bench(c3d_read_bench opticap::io)
opticap_add_bench(bvh_write_bench opticap::io)
opticap_add_bench(marker_render_bench opticap::synthetic)
opticap_add_bench(blob_detect_bench opticap::detect opticap_detect_opencv_baseline opticap::synthetic opencv_core)
opticap_add_bench(triangulation_bench opticap::triangulate opticap_bench_takes)
opticap_add_bench(reconstruction_pipeline_bench opticap::triangulate opticap_bench_takes)
opticap_add_bench(ik_bench opticap::solve opticap::synthetic)
opticap_add_bench(intrinsic_calibration_bench opticap::calib opticap::synthetic opencv_core opencv_calib3d)
opticap_add_bench(wand_calibration_bench opticap::calib opticap::synthetic)
