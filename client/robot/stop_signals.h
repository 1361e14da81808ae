// SIGINT and SIGTERM as a StopFlag: the first asks the loop to stop (stand, push, end),
// a second SIGINT stops at once (the brain is spooled for the next run).
#pragma once

#include "client/robot/control_loop.h"

namespace flocke::robot {

// Points the process's SIGINT and SIGTERM handlers at `stop` (one flag per process).
void install_stop_signals(StopFlag& stop);
// True once SIGINT or SIGTERM arrived (a remote stop sets the StopFlag but not this): the
// hardware backend's emergency stop is for signals, a remote stop stands the robot.
bool stop_signal_received();

}  // namespace flocke::robot
