# Radar module tests.
rl_add_test(radar_optics_test SOURCES optics_test.cc LIBS rl_radar rl_feature_sklearn_helpers)
rl_add_test(radar_line_msac_test SOURCES line_msac_test.cc LIBS rl_radar rl_feature_scene_helpers)
# Radar odometry (Kellner) and calibration.
rl_add_test(radar_ego_motion_test SOURCES ego_motion_test.cc LIBS rl_radar rl_radar_scene_helpers)
rl_add_test(radar_odr_test SOURCES odr_test.cc LIBS rl_radar rl_radar_scene_helpers rl_test_helpers)
rl_add_test(radar_calibration_test SOURCES calibration_test.cc LIBS rl_radar rl_radar_scene_helpers)
rl_add_test(radar_wheel_reference_test SOURCES wheel_reference_test.cc LIBS rl_radar rl_radar_scene_helpers)
rl_add_test(radar_scan_registration_test SOURCES scan_registration_test.cc LIBS rl_radar)
rl_add_test(radar_aggregation_test SOURCES aggregation_test.cc LIBS rl_radar)
rl_add_test(radar_features_test SOURCES features_test.cc LIBS rl_radar rl_io rl_feature_sklearn_helpers)
rl_add_test(radar_features_eval_test SOURCES features_eval_test.cc LIBS rl_eval)
