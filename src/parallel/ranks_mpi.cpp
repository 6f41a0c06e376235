// The MPI build's RankSession (ROADBRDF_MPI, `make mpi`): the ranks of MPI_COMM_WORLD. Only the thread that
// started the run calls MPI (MPI_THREAD_FUNNELED); the exchanges move byte strings, sized first.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "parallel/ranks.h"

namespace rb {

namespace {

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

class MpiWorld final : public RankGroup {
 public:
  MpiWorld() {
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::string> all_gather(const std::string& mine) const override {
    std::vector<long long> sizes(static_cast<std::size_t>(size_));
    long long n = static_cast<long long>(mine.size());
    check(MPI_Allgather(&n, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, MPI_COMM_WORLD), "MPI_Allgather");
    std::vector<std::string> all;
    gather_bytes(mine, sizes, true, all);
    return all;
  }
  void gather_to_root(const std::string& mine, std::vector<std::string>& all) const override {
    std::vector<long long> sizes(static_cast<std::size_t>(size_));
    long long n = static_cast<long long>(mine.size());
    check(MPI_Gather(&n, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD), "MPI_Gather");
    gather_bytes(mine, sizes, false, all);
  }
  std::string broadcast(const std::string& from_root) const override {
    long long n = static_cast<long long>(from_root.size());
    check(MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD), "MPI_Bcast");
    std::string out = rank_ == 0 ? from_root : std::string(static_cast<std::size_t>(n), '\0');
    send_in_pieces(out.data(), n, [](char* p, int count) {
      check(MPI_Bcast(p, count, MPI_BYTE, 0, MPI_COMM_WORLD), "MPI_Bcast");
    });
    return out;
  }
  bool any(bool mine) const override {
    int in = mine ? 1 : 0, out = 0;
    check(MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD), "MPI_Allreduce");
    return out != 0;
  }
  double max(double mine) const override {
    double out = 0;
    check(MPI_Allreduce(&mine, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
    return out;
  }

 private:
  // MPI counts are int: a message of more than 1 GiB goes in pieces.
  template <class Send>
  static void send_in_pieces(char* p, long long n, const Send& send) {
    constexpr long long kPiece = 1LL << 30;
    for (long long done = 0; done < n; done += kPiece)
      send(p + done, static_cast<int>(n - done < kPiece ? n - done : kPiece));
  }
  // The bytes behind `sizes`: point to point to rank 0 (and from there to all when `to_all`), in pieces.
  void gather_bytes(const std::string& mine, const std::vector<long long>& sizes, bool to_all,
                    std::vector<std::string>& all) const {
    if (rank_ == 0 || to_all)
      all.resize(static_cast<std::size_t>(size_));
    else
      all.clear();
    if (rank_ == 0) {
      all[0] = mine;
      for (int r = 1; r < size_; ++r) {
        all[r].resize(static_cast<std::size_t>(sizes[r]));  // within the capacity kept from earlier calls
        send_in_pieces(all[r].data(), sizes[r], [r](char* p, int count) {
          check(MPI_Recv(p, count, MPI_BYTE, r, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
        });
      }
    } else {
      // MPI_Send reads the buffer only (its pointer is not const in older MPI headers).
      char* data = const_cast<char*>(mine.data());
      send_in_pieces(data, static_cast<long long>(mine.size()), [](char* p, int count) {
        check(MPI_Send(p, count, MPI_BYTE, 0, 7, MPI_COMM_WORLD), "MPI_Send");
      });
    }
    if (to_all)
      for (int r = 0; r < size_; ++r) {
        if (rank_ != 0) all[r].resize(static_cast<std::size_t>(sizes[r]));
        send_in_pieces(all[r].data(), sizes[r], [](char* p, int count) {
          check(MPI_Bcast(p, count, MPI_BYTE, 0, MPI_COMM_WORLD), "MPI_Bcast");
        });
      }
  }
  int rank_ = 0, size_ = 1;
};

const MpiWorld* g_world = nullptr;

}  // namespace

RankSession::RankSession(int& argc, char**& argv) {
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    std::fputs("roadbrdf: MPI_Init_thread failed\n", stderr);
    std::_Exit(1);
  }
  g_world = new MpiWorld();
}

RankSession::~RankSession() { end(); }

void RankSession::end() {
  if (!g_world) return;
  delete g_world;
  g_world = nullptr;
  MPI_Finalize();
}

const RankGroup& RankSession::group() const { return g_world ? static_cast<const RankGroup&>(*g_world) : single_process(); }

void RankSession::abort_job(int status) {
  MPI_Abort(MPI_COMM_WORLD, status);
  std::_Exit(status);
}

std::string RankSession::library() {
  char version[MPI_MAX_LIBRARY_VERSION_STRING];
  int length = 0;
  MPI_Get_library_version(version, &length);
  std::string v(version, static_cast<std::size_t>(length));
  const auto end = v.find_first_of(",\n");
  return end == std::string::npos ? v : v.substr(0, end);
}

}  // namespace rb
