#include "suffusion/tools/interruption.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace suffusion::tools
{
namespace
{
// A fixed table, not a container: the handler may only read memory that no allocation moves and
// call async-signal-safe functions (unlink, _exit).
constexpr int slots = 64;
constexpr std::size_t path_capacity = 4096;
char paths[slots][path_capacity];
// Per slot: free, claimed by a thread that is writing its path, or published to the handler.
enum SlotState : int { free_slot, claimed, published };
std::atomic<int> state[slots];

extern "C" void remove_temporaries_and_exit(int signal_number)
{
  for (int slot = 0; slot < slots; ++slot)
    if (state[slot].load(std::memory_order_acquire) == published)
      unlink(paths[slot]);
  _exit(128 + signal_number);
}
}  // namespace

void exit_cleanly_on_interruption()
{
  struct sigaction action = {};
  action.sa_handler = remove_temporaries_and_exit;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int register_temporary(const std::string &path)
{
  if (path.size() >= path_capacity)
    return -1;
  for (int slot = 0; slot < slots; ++slot)
  {
    int expected = free_slot;
    if (!state[slot].compare_exchange_strong(expected, claimed))
      continue;
    std::memcpy(paths[slot], path.c_str(), path.size() + 1);
    state[slot].store(published, std::memory_order_release);
    return slot;
  }
  return -1;
}

void release_temporary(int slot)
{
  if (slot < 0)
    return;
  state[slot].store(free_slot, std::memory_order_release);
}
}  // namespace suffusion::tools
