# localizer: module targets are added below.
