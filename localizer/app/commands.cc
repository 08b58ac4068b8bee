#include "localizer/app/commands.h"

namespace rl::app {

// One row per subcommand; the order is the order of `localizer --help`.
// A row is listed only when its implementation is linked (see CMakeLists.txt).
const std::vector<Command>& Commands() {
  static const std::vector<Command> kCommands = {
#ifdef RL_HAVE_CMD_VALIDATE_DRIVE
      {"validate-drive", "Read every stream of a drive log and report counts or the first error",
       RunValidateDriveCommand},
#endif
#ifdef RL_HAVE_CMD_ODOMETRY
      {"odometry", "Radar odometry (Kellner) of a drive -> odometry.csv", RunOdometryCommand},
#endif
#ifdef RL_HAVE_CMD_CALIBRATE
      {"calibrate", "Offline radar mounting calibration of a drive -> calibration file",
       RunCalibrateCommand},
#endif
#ifdef RL_HAVE_CMD_EVAL_ODOMETRY
      {"eval-odometry", "Residuals of odometry.csv against truth.csv, with a plot",
       RunEvalOdometryCommand},
#endif
#ifdef RL_HAVE_CMD_FEATURES
      {"features", "Radar landmark features (OPTICS points, MSAC lines) -> features.csv",
       RunFeaturesCommand},
#endif
#ifdef RL_HAVE_CMD_EVAL_FEATURES
      {"eval-features", "Precision and recall of features against the true world",
       RunEvalFeaturesCommand},
#endif
#ifdef RL_HAVE_CMD_RUN
      {"run", "Graph-based localization / SLAM of a drive -> poses.csv", RunRunCommand},
#endif
#ifdef RL_HAVE_CMD_EVAL
      {"eval", "Accuracy of a localization run against truth.csv (Tab. I, Fig. 4, Fig. 5)",
       RunEvalCommand},
#endif
  };
  return kCommands;
}

}  // namespace rl::app
