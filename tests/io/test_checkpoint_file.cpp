// Checkpoint files (io/checkpoint_file.h): the policies for an existing checkpoint, the fingerprint check, the
// second-order store's round trip through a closed and reopened file, and the commit that leaves only the result.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/checkpoint_file.h"
#include "io/hdf5.h"

namespace fs = std::filesystem;
using namespace rb;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(ROADBRDF_TEST_TMP) / "io_checkpoint" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string fp_a = run_fingerprint("rtable", {{"surface", {{"n", 1.5}}}, {"threads", 2}}, {{"seed", 1}});

}  // namespace

TEST_CASE("fingerprint: sorted JSON without threads; FNV-1a 64 of published test vectors") {
  // The thread count does not change the result, so it does not change the fingerprint.
  CHECK(fp_a == run_fingerprint("rtable", {{"threads", 1}, {"surface", {{"n", 1.5}}}}, {{"seed", 1}}));
  CHECK(fp_a != run_fingerprint("rtable", {{"surface", {{"n", 1.6}}}}, {{"seed", 1}}));
  CHECK(fp_a != run_fingerprint("grid4d", {{"surface", {{"n", 1.5}}}}, {{"seed", 1}}));
  // FNV-1a 64 test vectors (Fowler, Noll, Vo): "" and "a".
  CHECK(fingerprint_hash("") == "cbf29ce484222325");
  CHECK(fingerprint_hash("a") == "af63dc4c8601ec8c");
}

TEST_CASE("checkpoint: created, kept cells survive a close, refused without a policy, resumed, committed") {
  const fs::path dir = fresh_dir("round_trip");
  const fs::path target = dir / "out.h5";
  CHECK(checkpoint_path_of(target) == dir / "out.h5.partial");
  {
    CheckpointFile cp(target, fp_a, "{}", CheckpointPolicy::refuse);
    CHECK_FALSE(cp.resumed());
    CheckpointSecondOrderStore store(cp, {{0, 580}, {kBrdfSecondOrderTable, 10}}, 1e9, 1000000);
    cp.mark_ready();
    store.record(0, 7, {0.25, 0.5, 4096, true});
    store.record(kBrdfSecondOrderTable, 9, {1.0 / 3.0, 1e-300, 1L << 40, false});
    store.flush();
    store.record(0, 8, {1.0, 1.0, 1, false});  // recorded but never flushed: lost, as after SIGKILL
    store.release();
  }  // destroyed without close(): still a valid file (every batch was flushed)
  CHECK(fs::exists(checkpoint_path_of(target)));
  CHECK_FALSE(fs::exists(target));

  CHECK_THROWS_AS(CheckpointFile(target, fp_a, "{}", CheckpointPolicy::refuse), CheckpointConflict);
  const std::string before = bytes_of(checkpoint_path_of(target));
  const std::string fp_b = run_fingerprint("rtable", {{"surface", {{"n", 1.6}}}}, {{"seed", 1}});
  try {
    CheckpointFile cp(target, fp_b, "{}", CheckpointPolicy::resume);
    FAIL("a resume with another fingerprint must be refused");
  } catch (const CheckpointConflict& e) {
    CHECK(std::string(e.what()).find("the scene differs") != std::string::npos);
    CHECK(std::string(e.what()).find("--restart") != std::string::npos);
  }
  CHECK(bytes_of(checkpoint_path_of(target)) == before);  // a refused resume changes nothing

  {
    CheckpointFile cp(target, fp_a, "{}", CheckpointPolicy::resume);
    CHECK(cp.resumed());
    CheckpointSecondOrderStore store(cp, {{0, 580}, {kBrdfSecondOrderTable, 10}});
    CHECK(store.known_cells() == 2);
    const auto c7 = store.known(0, 7);
    REQUIRE(c7.has_value());
    CHECK(c7->value == 0.25);
    CHECK(c7->std_error == 0.5);
    CHECK(c7->paths == 4096);
    CHECK(c7->at_budget);
    const auto g9 = store.known(kBrdfSecondOrderTable, 9);
    REQUIRE(g9.has_value());
    CHECK(g9->value == 1.0 / 3.0);  // bit for bit through float64
    CHECK(g9->std_error == 1e-300);
    CHECK(g9->paths == (1L << 40));
    CHECK_FALSE(store.known(0, 8).has_value());
    CHECK_FALSE(store.known(0, 6).has_value());
    store.release();
    h5::write_dataset(cp.root(), "result", {1}, std::vector<double>{42.0}.data());
    cp.commit();
  }
  CHECK_FALSE(fs::exists(checkpoint_path_of(target)));
  const h5::File f = h5::File::open_read_only(target.string());
  CHECK(f.root().members() == std::vector<std::string>{"result"});
}

TEST_CASE("checkpoint: an unreadable one is started over on resume; --restart discards a good one") {
  const fs::path dir = fresh_dir("corrupt");
  const fs::path target = dir / "out.h5";
  std::ofstream(checkpoint_path_of(target)) << "killed in the middle of a metadata write";
  std::string told;
  {
    CheckpointFile cp(target, fp_a, "{}", CheckpointPolicy::resume, [&](const std::string& m) { told = m; });
    CHECK_FALSE(cp.resumed());
    CHECK(told.find("not usable") != std::string::npos);
    cp.mark_ready();
  }
  {
    // Never made ready (killed during the set-up): nothing usable either.
    const fs::path t2 = dir / "unready.h5";
    { CheckpointFile cp(t2, fp_a, "{}", CheckpointPolicy::refuse); }
    told.clear();
    CheckpointFile cp(t2, fp_a, "{}", CheckpointPolicy::resume, [&](const std::string& m) { told = m; });
    CHECK_FALSE(cp.resumed());
    CHECK(told.find("set-up") != std::string::npos);
  }
  CheckpointFile cp(target, run_fingerprint("x", {}, {}), "{}", CheckpointPolicy::restart);
  CHECK_FALSE(cp.resumed());
}
