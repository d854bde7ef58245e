// scat-train --nproc N: starts N ranks of the same command on this machine, as torchrun
// --nproc_per_node would, and waits for them. Each child gets RANK, WORLD_SIZE, MASTER_ADDR
// (127.0.0.1) and MASTER_PORT (the parent's MASTER_PORT, or a free loopback port) and, when
// the command does not choose train.threads, an equal share of the cores. SIGINT and SIGTERM
// are passed on to every rank (which then stop together and save last.ckpt).
//
// Thread-safety: call from main() only (it forks and installs signal handlers).
#pragma once

#include <string>
#include <vector>

#include "core/util/status.h"

namespace scat::train {

// `argv` is the children's command line (argv[0] the program; no --nproc). Returns the
// exit code to use: 0 when every rank exited 0, else the first non-zero code (a signal is
// 128 + its number). INTERNAL when a rank cannot be started.
StatusOr<int> RunLocalRanks(int nproc, const std::vector<std::string>& argv, bool threads_chosen);

}  // namespace scat::train
