// The serial build's RankSession: one process, no MPI.
#include <cstdlib>

#include "parallel/ranks.h"

namespace rb {

namespace {
class SingleProcess final : public RankGroup {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<std::string> all_gather(const std::string& mine) const override { return {mine}; }
  void gather_to_root(const std::string& mine, std::vector<std::string>& all) const override {
    all.resize(1);
    all[0] = mine;
  }
  std::string broadcast(const std::string& from_root) const override { return from_root; }
  bool any(bool mine) const override { return mine; }
  double max(double mine) const override { return mine; }
};
}  // namespace

const RankGroup& single_process() {
  static const SingleProcess one;
  return one;
}

#if !defined(ROADBRDF_MPI)
RankSession::RankSession(int&, char**&) {}
RankSession::~RankSession() = default;
void RankSession::end() {}
const RankGroup& RankSession::group() const { return single_process(); }
void RankSession::abort_job(int status) { std::_Exit(status); }
std::string RankSession::library() { return "serial"; }
#endif

}  // namespace rb
