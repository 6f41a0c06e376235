#include "io_out/shared_outcome.h"

#include <exception>
#include <stdexcept>
#include <string>

#include "grids/interrupt.h"
#include "io_out/checkpoint_file.h"

namespace rb {

void run_on_root_shared(const RankGroup& ranks, const std::function<void()>& on_root) {
  std::exception_ptr failure;
  std::string outcome = "0";  // "0" normal; else kind and message
  if (ranks.is_root()) {
    try {
      on_root();
    } catch (const CheckpointConflict& e) {
      failure = std::current_exception();
      outcome.assign(1, 'c').append(e.what());
    } catch (const Interrupted& e) {
      failure = std::current_exception();
      outcome.assign(1, 'i').append(e.what());
    } catch (const std::exception& e) {
      failure = std::current_exception();
      outcome.assign(1, 'e').append(e.what());
    }
  }
  if (!ranks.distributed()) {
    if (failure) std::rethrow_exception(failure);
    return;
  }
  outcome = ranks.broadcast(outcome);
  if (failure) std::rethrow_exception(failure);
  if (outcome.empty() || outcome[0] == '0') return;
  const std::string message = outcome.substr(1);
  if (outcome[0] == 'c') throw CheckpointConflict(message);
  if (outcome[0] == 'i') throw Interrupted(message);
  throw std::runtime_error("rank 0: " + message);
}

}  // namespace rb
