‚
rexhead"fuzz