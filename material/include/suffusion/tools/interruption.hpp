#pragma once
// SIGINT and SIGTERM during a long run (a DEM stage, an FE stage, a fit): the temporaries of the
// output files being written are removed and the process exits 128 + the signal (130, 143) at
// once. Files already renamed are complete; the others are absent, never half written.

#include <string>

namespace suffusion::tools
{
/// Installs the handlers; every executable calls it first thing in main.
void exit_cleanly_on_interruption();

/// The temporary at `path` is removed by an interruption until released. Returns a slot, or -1
/// when all slots are taken (the temporary then just stays behind, as a .partial file).
int register_temporary(const std::string &path);
void release_temporary(int slot);
}  // namespace suffusion::tools
