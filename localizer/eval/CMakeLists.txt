# localizer/eval: accuracy figures and plots of the localizer's outputs against references.
add_library(rl_eval
  # Radar landmark features (Sec. III-C) against the true world, and their SVG plots.
  feature_eval.cc
  feature_eval_plot.cc
  # Localization accuracy (Tab. I), its CDF (Fig. 5) and error-coloured path (Fig. 4).
  localization_eval.cc
  localization_eval_plot.cc
  # Radar odometry residuals (Eq. 4) and the Fig. 6 plot.
  odometry_eval.cc
)
target_include_directories(rl_eval PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_eval PUBLIC rl_common Eigen3::Eigen)
