ò
rexhardware 