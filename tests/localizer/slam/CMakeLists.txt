rl_add_test(slam_factors_test SOURCES factors_test.cc LIBS rl_slam)
rl_add_test(slam_marginalization_test SOURCES marginalization_test.cc LIBS rl_slam)
rl_add_test(slam_association_test SOURCES association_test.cc map_index_test.cc map_alignment_test.cc landmark_grid_test.cc LIBS rl_slam)
rl_add_test(slam_map_consensus_test SOURCES map_consensus_test.cc LIBS rl_slam)
rl_add_test(slam_motion_test SOURCES motion_integrator_test.cc rigid_alignment_test.cc LIBS rl_slam)
rl_add_test(slam_localizer_test SOURCES graph_localizer_test.cc wrong_association_test.cc
            LIBS rl_slam rl_slam_test_scenes rl_test_helpers)
rl_add_test(slam_mrclam_test SOURCES mrclam_test.cc LIBS rl_slam rl_io rl_test_helpers)
rl_add_test(slam_reproducibility_test SOURCES reproducibility_test.cc LIBS rl_slam rl_slam_test_scenes rl_test_helpers)
