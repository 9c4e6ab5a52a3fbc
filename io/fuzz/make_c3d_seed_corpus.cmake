# Fills SEED_DIR with small real C3D files from DATA_DIR/c3d (those that
# exist: each processor type and storage, analog data, known defects), the
# starting corpus of c3d_reader_fuzz, and makes the empty CORPUS_DIR the
# fuzzer adds to. Run with cmake -P.
file(MAKE_DIRECTORY "${SEED_DIR}" "${CORPUS_DIR}")
set(seeds
  ezc3d_FP_Type3.c3d            # Intel float, analog
  ezc3d_Optotrak.c3d            # Intel float, truncated data
  sample02_dec_int.c3d          # DEC integer, header events
  sample02_pc_int.c3d           # Intel integer
  sample02_sgi_int.c3d          # SGI/MIPS integer
  sample02_dec_real.c3d         # DEC float (longer than -max_len: its head)
  sample02_sgi_real.c3d         # SGI/MIPS float (likewise)
  sample16_basketball.c3d       # float, no analog
  sample27_kyowadengyo.c3d      # header point count != POINT:USED
  sample30_admarche2.c3d        # odd fourth words
)
set(copied 0)
foreach(seed IN LISTS seeds)
  if(EXISTS "${DATA_DIR}/c3d/${seed}")
    file(COPY "${DATA_DIR}/c3d/${seed}" DESTINATION "${SEED_DIR}")
    math(EXPR copied "${copied} + 1")
  endif()
endforeach()
message(STATUS "c3d fuzz seeds: ${copied} file(s) from ${DATA_DIR}/c3d in ${SEED_DIR}")
