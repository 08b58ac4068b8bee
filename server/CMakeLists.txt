# server: module targets are added below.
