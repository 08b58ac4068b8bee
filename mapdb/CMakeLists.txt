# mapdb: module targets are added below.
