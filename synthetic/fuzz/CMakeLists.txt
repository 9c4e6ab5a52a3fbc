# libFuzzer target for the scene file parser (synthetic/scene_file.h), with
# the helpers of io/fuzz/CMakeLists.txt (added before this folder).
target_compile_options(opticap_synthetic PRIVATE -fsanitize=fuzzer-no-link)

block()
  set(OPTICAP_FUZZ_ARGS -runs=200000 -max_len=16384 -max_total_time=5 -timeout=10
      -rss_limit_mb=2048 -malloc_limit_mb=1024)
  opticap_add_fuzzer(scene_file_fuzz SEED_DIR scene_corpus FOLDER synthetic DEPS opticap::synthetic)
endblock()
