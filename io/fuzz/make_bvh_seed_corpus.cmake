# Fills SEED_DIR with links to the real BVH files in DATA_DIR/bvh (those that
# exist), part of the starting corpus of bvh_reader_fuzz beside the small
# hand-written files in bvh_corpus/, and makes the empty CORPUS_DIR the
# fuzzer adds to. Run with cmake -P.
file(MAKE_DIRECTORY "${SEED_DIR}" "${CORPUS_DIR}")
file(GLOB real_files "${DATA_DIR}/bvh/*.bvh")
set(linked 0)
foreach(real_file IN LISTS real_files)
  get_filename_component(name "${real_file}" NAME)
  file(CREATE_LINK "${real_file}" "${SEED_DIR}/${name}" SYMBOLIC COPY_ON_ERROR)
  math(EXPR linked "${linked} + 1")
endforeach()
message(STATUS "bvh fuzz seeds: ${linked} file(s) from ${DATA_DIR}/bvh in ${SEED_DIR}")
