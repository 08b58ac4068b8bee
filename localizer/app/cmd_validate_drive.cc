// `localizer validate-drive --drive DIR`: reads drive.json, every stream and the map of a drive
// log (rl-drive/1), prints counts per stream and sensor, the time span and the first error of
// each file with its location. Exit code 0 when the drive is valid, 1 when it is not, 2 for
// bad flags.

#include <iostream>
#include <string>

#include "common/flags.h"
#include "localizer/app/command_flags.h"
#include "localizer/app/commands.h"
#include "localizer/io/drive_validation.h"

namespace rl::app {

int RunValidateDriveCommand(int argc, const char* const* argv) {
  std::string drive;
  FlagParser flags("localizer validate-drive",
                   "Reads every stream of a drive log (rl-drive/1) and reports counts per stream "
                   "and sensor, the time span, and the first error of each file with its "
                   "location (file:line: column). Exit code 1 when the drive is not valid.");
  flags.AddString("drive", &drive, "drive folder (with drive.json)", /*required=*/true);
  if (const auto exit_code = ParseCommandFlags(flags, "localizer validate-drive", argc, argv)) return *exit_code;
  const io::DriveValidation validation = io::ValidateDrive(drive);
  std::cout << io::FormatValidationReport(validation);
  if (!validation.ok()) {
    std::cerr << "localizer validate-drive: " << validation.errors.front().message() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace rl::app
