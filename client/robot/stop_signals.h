// SIGINT and SIGTERM as a StopFlag: the first asks the loop to stop (stand, push, end),
// a second SIGINT stops at once (the brain is spooled for the next run).
#pragma once

#include "client/robot/control_loop.h"

namespace flocke::robot {

// Points the process's SIGINT and SIGTERM handlers at `stop` (one flag per process).
void install_stop_signals(StopFlag& stop);

}  // namespace flocke::robot
