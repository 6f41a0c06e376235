// The atlas (scene/atlas_spec.h, plan/atlas_job.h): the spec's checks and messages, each entry against the job of
// its own scene built by hand, and the round logic over several ranks: ranks simulated by threads that share a
// barrier (a RankGroup of the test's own), compared bit for bit with the serial run, with a resume on another
// number of ranks and with a stop agreed between rounds.
#include <doctest/doctest.h>

#include <atomic>
#include <barrier>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "grids/interrupt.h"
#include "parallel/ranks.h"
#include "thread_ranks.h"
#include "plan/atlas_job.h"
#include "plan/job.h"
#include "scene/atlas_spec.h"

using namespace rb;

namespace {

const char* kSpec = R"({
  "name": "test",
  "scene": {"surface": {"n": 1.5, "s": 0.55, "alpha_v": 0.2}},
  "axes": {"s": [0.3, 0.7, 1.2], "n": [1.4, 1.6], "alpha_sc_fraction": [0.5, 1.0]},
  "store": ["rtable", "Q0", "S1", "rho_surf"]
})";

std::string spec_error(const std::string& text) {
  try {
    parse_atlas_spec(text, "spec.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// A store in memory: some entries known at the start; records every round.
class MemoryStore : public AtlasEntryStore {
 public:
  std::map<std::size_t, std::vector<double>> known, recorded;
  std::vector<std::size_t> known_entries() const override {
    std::vector<std::size_t> out;
    for (const auto& [k, v] : known) out.push_back(k);
    return out;
  }
  std::vector<double> known_record(std::size_t k) const override { return known.at(k); }
  void record(const std::vector<std::size_t>& entries, const std::vector<double>& records) override {
    const std::size_t n = records.size() / std::max<std::size_t>(entries.size(), 1);
    for (std::size_t i = 0; i < entries.size(); ++i)
      recorded[entries[i]] = std::vector<double>(records.begin() + i * n, records.begin() + (i + 1) * n);
  }
};

// run_atlas on `ranks` threads; rank 0's result. Exceptions of the ranks: how many threw Interrupted.
AtlasResult run_on_ranks(const AtlasSpec& spec, int ranks, AtlasRunOptions options, int* interrupted = nullptr) {
  SharedExchange shared(ranks);
  AtlasResult root;
  std::atomic<int> stopped{0};
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      ThreadRank group(r, shared);
      AtlasRunOptions mine = options;
      if (r != 0) mine.store = nullptr;
      try {
        AtlasResult out = run_atlas(spec, group, mine);
        if (r == 0) root = std::move(out);
      } catch (const Interrupted&) {
        ++stopped;
      }
    });
  for (std::thread& t : threads) t.join();
  if (interrupted) *interrupted = stopped;
  return root;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("atlas spec: axes in the given order, C order of the entries, lin and log spacing") {
  const AtlasSpec spec = parse_atlas_spec(kSpec, "spec.json");
  REQUIRE(spec.axes.size() == 3);
  CHECK(spec.axes[0].name == "s");
  CHECK(spec.axes[1].name == "n");
  CHECK(spec.axes[2].name == "alpha_sc_fraction");
  CHECK(spec.entries == 12);
  CHECK(atlas_entry_index(spec, 7) == std::vector<std::size_t>{1, 1, 1});  // 7 = 1*4 + 1*2 + 1
  const AtlasSpec lin = parse_atlas_spec(
      R"({"scene": {"surface": {"n": 1.5, "s": 0.5}}, "axes": {"s": {"start": 0.2, "stop": 1.0, "count": 5}, "alpha_v": {"start": 0.01, "stop": 1, "count": 3, "spacing": "log"}}})",
      "x");
  CHECK(lin.axes[0].values == std::vector<double>{0.2, 0.2 + 0.8 * 0.25, 0.2 + 0.8 * 0.5, 0.2 + 0.8 * 0.75, 1.0});
  CHECK(lin.axes[1].values.front() == 0.01);
  CHECK(lin.axes[1].values[1] == doctest::Approx(0.1).epsilon(1e-14));
  CHECK(lin.axes[1].values.back() == 1.0);
  CHECK(lin.store.Q0);
  CHECK_FALSE(lin.store.rtable);
}

TEST_CASE("atlas spec: an axis of the single-scattering share, for a base scene with or without a volume lobe") {
  for (const char* volume : {"", R"(, "volume": {"type": "rough_diffuse", "roughness": 0.3})"}) {
    CAPTURE(volume);
    const AtlasSpec spec = parse_atlas_spec(std::string(R"({"scene": {"surface": {"n": 1.5, "s": 0.5)") + volume +
                                                R"(}}, "axes": {"volume_single_scattering": [0, 0.5, 1]}})",
                                            "spec.json");
    REQUIRE(spec.axes.size() == 1);
    for (std::size_t k = 0; k < 3; ++k) {
      const Scene s = atlas_entry_scene(spec, k);
      CHECK(s.surface.volume.single_scattering == spec.axes[0].values[k]);
      CHECK(s.surface.volume.type == (*volume ? VolumeLobeType::rough_diffuse : VolumeLobeType::lambertian));
    }
  }
  const std::string e = spec_error(R"({"scene": {"surface": {"n": 1.5, "s": 0.5}}, "axes": {"volume_single_scattering": [0.5, 1.5]}})");
  CHECK(e.find("axes.volume_single_scattering[1] 1.5 is out of range") != std::string::npos);
}

TEST_CASE("atlas spec: an axis of the single scatterers' asymmetry, beside a share") {
  const AtlasSpec spec = parse_atlas_spec(R"({"scene": {"surface": {"n": 1.5, "s": 0.5, "volume": {"type": "lambertian",
      "single_scattering": 0.4}}}, "axes": {"volume_phase_asymmetry": [-0.5, 0, 0.9]}})", "spec.json");
  REQUIRE(spec.axes.size() == 1);
  for (std::size_t k = 0; k < 3; ++k) {
    const Scene s = atlas_entry_scene(spec, k);
    CHECK(s.surface.volume.phase_asymmetry == spec.axes[0].values[k]);
    CHECK(s.surface.volume.single_scattering == 0.4);
  }
  const std::string e = spec_error(R"({"scene": {"surface": {"n": 1.5, "s": 0.5}}, "axes": {"volume_phase_asymmetry": [0.5, 0.99]}})");
  CHECK(e.find("axes.volume_phase_asymmetry[1] 0.99 is out of range") != std::string::npos);
}

TEST_CASE("atlas spec: bad input names the field and the allowed range") {
  const std::string base = R"("scene": {"surface": {"n": 1.5, "s": 0.5}})";
  auto spec = [&](const std::string& rest) { return "{" + base + ", " + rest + "}"; };
  std::string e = spec_error(spec(R"("axes": {"n": [1.5, 0.9]})"));
  CHECK(e.find("axes.n[1]") != std::string::npos);
  e = spec_error(spec(R"("axes": {"n": [0.5, 1.5]})"));
  CHECK(e.find("axes.n[0] 0.5 is out of range") != std::string::npos);
  CHECK(e.find(">= 1") != std::string::npos);
  e = spec_error(spec(R"("axes": {"s": [0, 1]})"));
  CHECK(e.find("axes.s[0]") != std::string::npos);
  CHECK(e.find("> 0") != std::string::npos);
  e = spec_error(spec(R"("axes": {"alpha_sc_fraction": [1.5]})"));
  CHECK(e.find("axes.alpha_sc_fraction[0] 1.5 is out of range") != std::string::npos);
  e = spec_error(spec(R"("axes": {"roughness": [1]})"));
  CHECK(e.find("axes") != std::string::npos);
  e = spec_error(spec(R"("axes": {"shape": [3, 4]})"));
  CHECK(e.find("axes.shape: not a parameter of the base scene") != std::string::npos);
  e = spec_error(spec(R"("axes": {"n": {"start": 1.5, "stop": 1.2, "count": 3}})"));
  CHECK(e.find("axes.n.stop") != std::string::npos);
  e = spec_error(spec(R"("axes": {"n": {"start": 1.2, "stop": 1.5, "count": 0}})"));
  CHECK(e.find("axes.n") != std::string::npos);
  e = spec_error(spec(R"("axes": {"n": [1.5]}, "store": ["Q7"])"));
  CHECK(e.find("store") != std::string::npos);
  e = spec_error(spec(R"("axes": {"n": {"start": 1, "stop": 2, "count": 1000}, "s": {"start": 0.1, "stop": 2, "count": 1001}})"));
  CHECK(e.find("at most 1000000") != std::string::npos);
  e = spec_error(spec(R"("axes": {"n": {"start": 1, "stop": 2, "count": 1000}, "s": {"start": 0.1, "stop": 2, "count": 300}}, "store": ["rtable"])"));
  CHECK(e.find("GiB") != std::string::npos);
  // A combination that is not a surface (alpha_s + f > 1 at a corner) is found before any work.
  e = spec_error(spec(R"("axes": {"alpha_s": [0.1, 0.6], "alpha_sc_fraction": [0.2, 0.6]})"));
  CHECK(e.find("alpha_s = 0.6") != std::string::npos);
  e = spec_error(R"({"scene": {"surface": {"n": 0.5, "s": 0.5}}, "axes": {"n": [1.5]}})");
  CHECK(e.find("scene: surface.n") != std::string::npos);
  e = spec_error(R"({"scene": {"surface": {"n": 1.5, "s": 0.5}, "outputs": {"rtable": {"observation_angles_deg": [1, 2]}}}, "axes": {"n": [1.5]}})");
  CHECK(e.find("observation_angle_deg") != std::string::npos);
  e = spec_error(R"({"scene": {"surface": {"n": 1.5, "s": 0.5}}, "axes": {"n": [1.5], "n": [1.6]}})");
  CHECK(e.find("given twice") != std::string::npos);
}

TEST_CASE("atlas entry = the job of its scene written by hand") {
  const AtlasSpec spec = parse_atlas_spec(kSpec, "spec.json");
  const std::size_t k = 9;  // s = 1.2, n = 1.4, f = 1.0
  nlohmann::json j = {{"surface", {{"n", 1.4}, {"s", 1.2}, {"alpha_v", 0.2}, {"alpha_sc", 1.0 * (0.25 * 1.2 * 1.2)}}}};
  Scene scene = parse_scene(j.dump(), "by hand");
  scene.threads = 1;
  const JobResult job = run_job(scene);
  const std::vector<double> rec = compute_atlas_entry(spec, k);
  CHECK(rec[kAtlasQ0] == job.rtables[0].integrals.Q0);
  CHECK(rec[kAtlasS1] == job.rtables[0].integrals.S1);
  CHECK(std::memcmp(&rec[kAtlasRTable], job.rtables[0].r.data(), 580 * sizeof(double)) == 0);
  CHECK(rec[atlas_rho_surf_offset(spec.store)] == job.rho_surf(0.0));
}

TEST_CASE("atlas over simulated ranks: bit-identical to the serial run, resumable on another rank count, stops together") {
  const AtlasSpec spec = parse_atlas_spec(kSpec, "spec.json");
  AtlasRunOptions options;
  options.threads = 1;
  options.entries_per_thread = 1;
  const AtlasResult serial = run_atlas(spec, single_process(), options);
  REQUIRE(serial.records.size() == 12 * atlas_entry_doubles(spec.store));
  for (int ranks : {2, 3}) {
    const AtlasResult distributed = run_on_ranks(spec, ranks, options);
    CHECK(same_bits(distributed.records, serial.records));
    CHECK(distributed.computed == 12);
  }
  // A stop requested before the start: every rank stops after the first round (one entry per rank).
  std::atomic<bool> stop{true};
  MemoryStore first;
  AtlasRunOptions stopping = options;
  stopping.stop = &stop;
  stopping.store = &first;
  int interrupted = 0;
  run_on_ranks(spec, 3, stopping, &interrupted);
  CHECK(interrupted == 3);
  CHECK(first.recorded.size() == 3);
  // Resumed on 2 ranks from what the 3 recorded: the same bits.
  MemoryStore resume;
  resume.known = first.recorded;
  AtlasRunOptions resuming = options;
  resuming.store = &resume;
  const AtlasResult resumed = run_on_ranks(spec, 2, resuming);
  CHECK(resumed.resumed == 3);
  CHECK(resumed.computed == 9);
  CHECK(same_bits(resumed.records, serial.records));
  CHECK(resume.recorded.size() == 9);
}
