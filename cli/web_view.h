#pragma once
// The supervisor's web view: `s2g supervise SCAN --serve [PORT] [-o seeds.yaml]`.
#include <string>

namespace s2g::cli {

/// Serves the web view of the scan on http://127.0.0.1:PORT/ until SIGINT, SIGTERM or /quit: the
/// page shows the scan's points, a person clicks seeds and runs supervised-modeling operations on
/// them (the same seed-file parsing and modeling as `s2g model --seeds`) and saves the seed file to
/// `out` (default: seeds.yaml beside the scan). Throws Failure on an unreadable scan or a busy
/// port.
void ServeSupervisor(const std::string& scan, int port, std::string out);

}  // namespace s2g::cli
