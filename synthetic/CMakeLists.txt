# Each part of the synthetic capture adds its sources to its own list.

# Seeded random numbers.
set(OPTICAP_SYNTHETIC_RANDOM_SOURCES src/seeded_random.cc)
# Subject (skeleton, marker set, body capsules) and motions.
set(OPTICAP_SYNTHETIC_SUBJECT_SOURCES)
# Camera rigs.
set(OPTICAP_SYNTHETIC_RIG_SOURCES)
# Marker imaging, visibility, ghosts.
set(OPTICAP_SYNTHETIC_IMAGING_SOURCES)
# Calibration objects: boards, wand, L-frame.
set(OPTICAP_SYNTHETIC_CALIBRATION_SOURCES)
# Scenes and the capture that writes them out.
set(OPTICAP_SYNTHETIC_SCENE_SOURCES)

opticap_add_library(synthetic
  SOURCES
    ${OPTICAP_SYNTHETIC_RANDOM_SOURCES}
    ${OPTICAP_SYNTHETIC_SUBJECT_SOURCES}
    ${OPTICAP_SYNTHETIC_RIG_SOURCES}
    ${OPTICAP_SYNTHETIC_IMAGING_SOURCES}
    ${OPTICAP_SYNTHETIC_CALIBRATION_SOURCES}
    ${OPTICAP_SYNTHETIC_SCENE_SOURCES}
  PUBLIC_DEPS opticap::core opticap::io
  PRIVATE_DEPS glm::glm apriltag::apriltag
)

opticap_add_test(synthetic seeded_random_test SOURCES src/seeded_random_test.cc DEPS opticap::synthetic)

# Tests of the subject and motions.

# Tests of the rigs.

# Tests of imaging.

# Tests of the calibration objects.

# Tests of scenes.
