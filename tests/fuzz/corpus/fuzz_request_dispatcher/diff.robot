r
rexheadhead