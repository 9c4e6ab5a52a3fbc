opticap_add_library(triangulate
  SOURCES
    # frame reconstruction (correspondence, triangulation)
    src/triangulation_options.cc
    src/prepared_rig.cc
    src/point_triangulation.cc
    src/reconstruct_frame.cc
    src/brute_force_reconstruct.cc
    src/frame_blobs.cc
    # tracking and gap filling
    src/polynomial_fit.cc
    src/min_cost_assignment.cc
    src/tracker.cc
    src/gap_filling.cc
    src/trajectory_filter.cc
    # labelling
    src/labelling_template.cc
    src/template_geometry.cc
    src/labelling_workspace.cc
    src/track_distances.cc
    src/segment_placement.cc
    src/label_pair_model.cc
    src/pose_identification.cc
    src/standing_identification.cc
    src/window_identification.cc
    src/track_reidentification.cc
    src/swap_detection.cc
    src/label_tracks.cc
    # the whole take
    src/take_reconstruction.cc
  PUBLIC_DEPS opticap::core
)

# A ring rig for the frame tests; labelled trajectories cut into tracks and
# scored, for the labelling tests.
opticap_add_test_support(opticap_triangulate_test_support SOURCES src/test_ring_rig.cc src/labelling_test_support.cc
  DEPS opticap::triangulate opticap::synthetic)

opticap_add_test(triangulate prepared_rig_test SOURCES src/prepared_rig_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support)
opticap_add_test(triangulate point_triangulation_test SOURCES src/point_triangulation_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support)
opticap_add_test(triangulate reconstruct_frame_test SOURCES src/reconstruct_frame_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support)
opticap_add_test(triangulate brute_force_reconstruct_test SOURCES src/brute_force_reconstruct_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support)
opticap_add_test(triangulate min_cost_assignment_test SOURCES src/min_cost_assignment_test.cc DEPS opticap::triangulate)
opticap_add_test(triangulate tracker_test SOURCES src/tracker_test.cc DEPS opticap::triangulate)
opticap_add_test(triangulate gap_filling_test SOURCES src/gap_filling_test.cc DEPS opticap::triangulate)
opticap_add_test(triangulate trajectory_filter_test SOURCES src/trajectory_filter_test.cc DEPS opticap::triangulate)
opticap_add_test(triangulate segment_placement_test SOURCES src/segment_placement_test.cc DEPS opticap::triangulate)
opticap_add_test(triangulate take_reconstruction_test SOURCES src/take_reconstruction_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support)
opticap_add_test(triangulate take_reconstruction_bad_input_test SOURCES src/take_reconstruction_bad_input_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support)

# Labelling: template, synthetic walks, swaps.
opticap_add_test(triangulate labelling_test SOURCES src/labelling_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support opticap::synthetic)
opticap_add_test(triangulate pose_identification_test SOURCES src/pose_identification_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support opticap::synthetic opticap::io)
opticap_add_test(triangulate labelling_real_data_test SOURCES src/labelling_real_data_test.cc
                 DEPS opticap::triangulate opticap_triangulate_test_support opticap::synthetic opticap::io
                 LABELS real_data)
