# localizer/eval: accuracy figures (pure functions over drive-log records).
rl_add_test(eval_odometry_eval_test
  SOURCES odometry_eval_test.cc
  LIBS rl_eval rl_common)
