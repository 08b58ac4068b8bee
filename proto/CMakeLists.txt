# proto: module targets are added below.
