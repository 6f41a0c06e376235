#include "io_out/grid4d_file.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>

#include "grids/brdf_grid4d.h"
#include "grids/interrupt.h"
#include "io_out/brdf4d_file.h"
#include "io_out/result_file.h"
#include "io_out/shared_grid4d_sink.h"
#include "io_out/shared_outcome.h"
#include "parallel/stopwatch.h"
#include "plan/effect_plan.h"
#include "plan/grid4d_job.h"

namespace rb {

namespace {

// The plane records of a checkpoint (/checkpoint/brdf4d): which theta_i planes are in /brdf4d, and their
// specular albedo (the writer's finish() needs it for every plane, also those of an earlier run).
struct PlaneRecords {
  std::vector<std::uint8_t> done;
  std::vector<double> specular_albedo;
  std::vector<double> second_order_worst;  // per plane: its largest second-order stderr relative to q1 (0 without)
  std::vector<double> checksum;  // per plane: record_checksum(run, (plane, its chunks' checksum)), exact in float64
  h5::Dataset done_ds, spec_ds, sum_ds, worst_ds;
};

// A plane's record checksum: the chunks' checksum keyed by the run and the plane.
double plane_record(const CheckpointFile& cp, std::size_t i, std::uint32_t chunks) {
  const std::uint64_t data[2] = {i, chunks};
  return static_cast<double>(record_checksum(cp.fingerprint_hash(), data, sizeof data));
}

// The planes recorded as done whose chunks no longer give their checksum (an altered or damaged checkpoint) are
// marked to be computed again; returns how many.
std::size_t reject_altered_planes(const CheckpointFile& cp, const Axes4D& axes, PlaneRecords& rec) {
  const h5::Group root = cp.root();
  const int fd = h5::posix_descriptor(root);
  std::size_t rejected = 0;
  for (std::size_t i = 0; i < rec.done.size(); ++i) {
    if (!rec.done[i]) continue;
    if (rec.checksum[i] != plane_record(cp, i, stored_plane_checksum(root, axes, i, fd))) {
      rec.done[i] = 0;
      ++rejected;
    }
  }
  return rejected;
}

bool rtables_recorded(const CheckpointFile& cp) {
  const h5::Group st = cp.state();
  return st.has_attribute("rtables_done") && st.read_int64_attribute("rtables_done") == 1;
}

// The checkpoint's plane records. A fresh checkpoint gets them (and is marked ready); a resumed one has them read
// back, the planes whose stored chunks fail their checksum rejected, and the result groups a killed run may have
// left removed (the r-tables stay if they were recorded as complete).
void open_plane_records(CheckpointFile& cp, const Axes4D& axes, PlaneRecords& rec,
                        const std::function<void(const std::string&)>& note) {
  const std::size_t nt = axes.theta_deg.size();
  rec.done.assign(nt, 0);
  rec.specular_albedo.assign(nt, 0.0);
  rec.second_order_worst.assign(nt, 0.0);
  rec.checksum.assign(nt, 0.0);
  if (!cp.resumed()) {
    // Written whole now: later writes change raw data only.
    const h5::Group g = cp.state().create_group("brdf4d");
    rec.done_ds = h5::write_dataset(g, "planes_done", {nt}, rec.done.data());
    rec.spec_ds = h5::write_dataset(g, "specular_albedo", {nt}, rec.specular_albedo.data());
    rec.worst_ds = h5::write_dataset(g, "second_order_worst", {nt}, rec.second_order_worst.data());
    rec.sum_ds = h5::write_dataset(g, "plane_checksum", {nt}, rec.checksum.data());
    cp.mark_ready();
    return;
  }
  cp.clear_results(rtables_recorded(cp) ? std::vector<std::string>{"brdf4d", "rtable"} : std::vector<std::string>{"brdf4d"});
  const h5::Group root = cp.root();
  for (const char* name : {"brdf4d/rho_surf", "brdf4d/specular_albedo", "brdf4d/second_order_field"})
    if (root.exists(name)) root.remove(name);
  const h5::Group st = cp.state();
  rec.done_ds = st.open_dataset("brdf4d/planes_done");
  rec.spec_ds = st.open_dataset("brdf4d/specular_albedo");
  rec.worst_ds = st.open_dataset("brdf4d/second_order_worst");
  rec.sum_ds = st.open_dataset("brdf4d/plane_checksum");
  if (rec.done_ds.size() != nt || rec.spec_ds.size() != nt || rec.sum_ds.size() != nt || rec.worst_ds.size() != nt)
    throw h5::Error("checkpoint " + rec.done_ds.path() + " does not match the grid's axes");
  const std::vector<double> done = rec.done_ds.read_doubles();
  rec.done.assign(done.begin(), done.end());
  rec.specular_albedo = rec.spec_ds.read_doubles();
  rec.second_order_worst = rec.worst_ds.read_doubles();
  rec.checksum = rec.sum_ds.read_doubles();
  const std::size_t rejected = reject_altered_planes(cp, axes, rec);
  for (std::size_t i = 0; i < nt; ++i)
    if (!rec.done[i]) rec.second_order_worst[i] = 0.0;
  if (rejected > 0 && note)
    note("checkpoint '" + cp.path().string() + "': " + std::to_string(rejected) +
         " recorded theta_i planes fail their checksum: they are computed again");
}

// /brdf4d of a checkpoint: reopened when an earlier run of it created the group, created otherwise. Its layout
// (with the second-order terms or not) is the plan's, the same in every run of one scene.
std::unique_ptr<Brdf4DWriter> open_brdf4d(const h5::Group& root, const Axes4D& axes, const Brdf4DStorage& storage) {
  if (root.exists("brdf4d")) return std::make_unique<Brdf4DWriter>(Brdf4DWriter::Reopen{}, root, axes, storage);
  return std::make_unique<Brdf4DWriter>(root, axes, storage);
}

// The job's planes into the writer; with a checkpoint each plane is recorded once its chunks are on disk.
class FileSink final : public EncodedBlockSink {
 public:
  FileSink(Brdf4DWriter& writer, PlaneRecords& rec, CheckpointFile* cp) : writer_(writer), rec_(rec), cp_(cp) {}
  bool has_plane(std::size_t i) const override { return rec_.done[i] != 0; }
  void write(const Plane4D& plane) override {
    writer_.write_plane(plane, record(plane.theta_i_index, plane.specular_albedo[0],
                                      plane.second_order_worst_relative_std_error, plane.last_of_plane));
  }
  void write_encoded(EncodedBlock block) override {
    auto after = record(block.theta_i_index, block.specular_albedo, block.second_order_worst, block.last_of_plane);
    writer_.write_encoded(std::move(block), std::move(after));
  }
  void drain() override { writer_.wait(); }
  EncodedBlock spare_block() override { return writer_.spare_block(); }

 private:
  // What follows the block's chunks on disk: with a checkpoint, a plane's last block records it (its chunks and
  // its albedo on disk first, then its flag, io_out/checkpoint_file.h), on the writer's thread after the chunks,
  // with copies of the records as they stand with this plane in them.
  std::function<void(std::uint32_t)> record(std::size_t i, double specular_albedo, double worst, bool last_of_plane) {
    rec_.specular_albedo[i] = specular_albedo;
    rec_.second_order_worst[i] = std::max(rec_.second_order_worst[i], worst);  // over the plane's blocks
    if (!cp_ || !last_of_plane) return {};
    rec_.done[i] = 1;
    const hsize_t nt = rec_.done.size();
    return [&rec = rec_, cp = cp_, nt, i, spec = rec_.specular_albedo, worst_of = rec_.second_order_worst,
            done = rec_.done](std::uint32_t chunks) {
      // The checksum is kept in `rec` (the writer's thread owns it until drained), then written with the albedo.
      rec.checksum[i] = plane_record(*cp, i, chunks);
      rec.spec_ds.write_slab({0}, {nt}, spec.data());
      rec.worst_ds.write_slab({0}, {nt}, worst_of.data());
      rec.sum_ds.write_slab({0}, {nt}, rec.checksum.data());
      cp->flush();
      rec.done_ds.write_slab({0}, {nt}, done.data());
      cp->flush();
    };
  }
  Brdf4DWriter& writer_;
  PlaneRecords& rec_;
  CheckpointFile* cp_;
};

void copy_run_figures(const Grid4DRun& run, Grid4DJobReport& rep) {
  rep.second_order = run.second_order_field != nullptr;
  if (rep.second_order) {
    rep.second_order_seconds = run.second_order_seconds;
    rep.second_order_field = run.second_order_field->report();
    rep.second_order_worst_relative_std_error = run.second_order_worst_relative_std_error;
  }
  rep.rho_seconds = run.rho_seconds;
  rep.planes_resumed = run.planes_skipped;
  rep.compute_seconds = run.stats.compute_seconds;
  rep.write_seconds = run.stats.sink_seconds;
  rep.rho_evaluations = run.stats.rho_evaluations;
  rep.fast_kernel = run.stats.fast_kernel;
  rep.lobes_computed = run.stats.lobes_computed;
  rep.blocks_per_plane = run.stats.blocks_per_plane;
}

// Streams the grid through the sink (shared over the ranks when there are several), finishes /brdf4d and fills
// the report's grid figures.
void stream_to_writer(Brdf4DWriter& writer, PlaneRecords& rec, CheckpointFile* cp, const JobResult& job,
                      const Scene& scene, const Axes4D& axes, const ProgressFn& progress,
                      const std::atomic<bool>* stop, const RankGroup& ranks, const Brdf4DStorage& storage,
                      Grid4DJobReport& rep) {
  const auto tg = std::chrono::steady_clock::now();
  FileSink file_sink(writer, rec, cp);
  std::optional<SharedGrid4DSink> shared;
  if (ranks.distributed()) shared.emplace(ranks, axes, storage, &file_sink, stop);
  Grid4DSink& sink = shared ? static_cast<Grid4DSink&>(*shared) : file_sink;
  const Grid4DRun run = stream_grid4d(job, scene, axes, sink, progress, stop, &ranks);
  // The worst cell over every plane, those of an earlier run too: the file does not depend on who computed what.
  const double worst = *std::max_element(rec.second_order_worst.begin(), rec.second_order_worst.end());
  writer.finish(run.rho, rec.specular_albedo, run.second_order_field.get(), worst);
  copy_run_figures(run, rep);
  if (rep.second_order) rep.second_order_worst_relative_std_error = worst;
  if (shared) {
    rep.planes_resumed = shared->planes_stored_before();
    rep.exchange_seconds = shared->exchange_seconds();
    rep.encode_seconds = shared->encode_seconds();
    rep.bytes_received = shared->bytes_received();
  }
  rep.store_seconds = writer.store_seconds();
  rep.raw_bytes = writer.raw_bytes();
  rep.stored_bytes = writer.stored_bytes();
  rep.grid_seconds = seconds_since(tg);
}

// A rank other than 0: its share of the planes, encoded and sent to rank 0; no file.
void stream_to_root(const JobResult& job, const Scene& scene, const Axes4D& axes, const ProgressFn& progress,
                    const std::atomic<bool>* stop, const RankGroup& ranks, const Brdf4DStorage& storage,
                    Grid4DJobReport& rep) {
  const auto tg = std::chrono::steady_clock::now();
  SharedGrid4DSink sink(ranks, axes, storage, nullptr, stop);
  const Grid4DRun run = stream_grid4d(job, scene, axes, sink, progress, stop, &ranks);
  copy_run_figures(run, rep);
  rep.planes_resumed = sink.planes_stored_before();
  rep.exchange_seconds = sink.exchange_seconds();
  rep.encode_seconds = sink.encode_seconds();
  rep.grid_seconds = seconds_since(tg);
}

// A job's own check of a reopened 4D checkpoint: the chunks of the planes recorded as written, and every chunk in
// the index, are in the file.
CheckpointCheck chunks_check(const Axes4D& axes, const std::string& path) {
  return [&axes, file = checkpoint_path_of(path)](const h5::Group& root) -> std::string {
    if (!root.exists("checkpoint/brdf4d/planes_done")) return "";
    const std::vector<double> done = root.open_dataset("checkpoint/brdf4d/planes_done").read_doubles();
    // /brdf4d is created after the r-tables: a run may have ended before it.
    if (!root.exists("brdf4d"))
      return std::any_of(done.begin(), done.end(), [](double d) { return d != 0.0; })
                 ? "theta_i planes are recorded as written but /brdf4d is missing"
                 : "";
    return check_brdf4d_chunks(root, axes, std::vector<std::uint8_t>(done.begin(), done.end()),
                               std::filesystem::file_size(file));
  };
}

}  // namespace

namespace {

// The r-tables of the 4D job, or, when the checkpoint keeps them, the model and the rho_surf table alone.
// `recorded` (the checkpoint has the r-tables) is rank 0's knowledge, shared with every rank.
JobResult rtables_of_job(const Scene& scene, const Scene& scene_in, CheckpointFile* cp, bool recorded,
                         const ProgressFn& progress, const CheckpointRequest& checkpoint, const RankGroup& ranks) {
  JobResult job;
  if (recorded) {
    job = prepare_job(scene, &ranks);
    const std::string effects = ranks.broadcast(cp ? cp->state().read_string_attribute("effects") : std::string());
    job.effects = nlohmann::json::parse(effects).get<std::vector<std::string>>();
    if (grid4d_has_second_order(job, scene)) {  // the energy correction of the planes: the same curve again
      const SecondOrderSettings& so = scene.second_order;
      job.rho_surf_second_order =
          SecondOrderAlbedoCurve(*job.model, so.seed, so.rho_nodes, so.rho_paths, job.threads, &ranks);
    }
    return job;
  }
  job = run_job(scene, progress, JobCheckpoint{nullptr, checkpoint.stop, &ranks});
  if (cp) {
    // The tables first (flush), then the record that they are complete (flush).
    write_rtable_groups(cp->root(), scene_in, job.rtables, job.spectral_rtables ? &*job.spectral_rtables : nullptr);
    cp->flush();
    const h5::Group st = cp->state();
    st.set_attribute("effects", nlohmann::json(job.effects).dump());
    st.set_attribute("rtables_done", std::int64_t{1});
    cp->flush();
  }
  return job;
}

}  // namespace

Grid4DJobReport run_grid4d_to_file(const Scene& scene_in, const std::string& path, int deflate_level,
                                   const ProgressFn& progress, const CheckpointRequest& checkpoint,
                                   const RankGroup& ranks) {
  const auto t0 = std::chrono::steady_clock::now();
  const BrdfRequest request = scene_in.brdf ? *scene_in.brdf : BrdfRequest{};
  Scene scene = scene_in;
  scene.brdf.reset();  // run_job computes the r-tables only
  const Axes4D axes = uniform_axes_4d(request.theta_step(true), request.phi_step(true));
  Grid4DJobReport rep;
  rep.n_theta = axes.theta_deg.size();
  rep.n_phi = axes.phi_deg.size();
  rep.cells = axes.cells();
  rep.ranks = ranks.size();
  // A distributed run always builds its file in a checkpoint (rank 0's): a lost rank must not lose the others'.
  const bool checkpointed = checkpoint.enabled || ranks.distributed();

  // With a checkpoint: open it (or refuse) and its plane records before any computation; /brdf4d once the plan
  // has said whether the grid has second order. Rank 0 alone, telling the others how that went. Declared in this
  // order so that they are destroyed in reverse: the writer stores planes on its own thread, with `rec` and the
  // checkpoint in use there, and its destructor waits for that thread; whatever ends the run early, the records
  // and the file outlive it.
  std::optional<CheckpointFile> cp;
  PlaneRecords rec;
  std::unique_ptr<Brdf4DWriter> writer;
  if (checkpointed)
    run_on_root_shared(ranks, [&] {
      const nlohmann::json settings = {{"grid", "4d"}, {"theta_step_deg", request.theta_step(true)},
                                       {"phi_step_deg", request.phi_step(true)}, {"deflate", deflate_level}};
      cp.emplace(path, run_fingerprint("grid4d", scene_in, settings), scene_to_json(scene_in).dump(),
                 checkpoint.policy, checkpoint.note, chunks_check(axes, path));
      open_plane_records(*cp, axes, rec, checkpoint.note);
    });

  // The r-tables. A checkpoint keeps them once written (their exact Q0/Qd integrals and, with second order, their
  // random walks are the costly part): a resumed run then rebuilds only the model and the rho_surf table.
  const bool recorded = ranks.broadcast(cp && cp->resumed() && rtables_recorded(*cp) ? "1" : "0") == "1";
  JobResult job = rtables_of_job(scene, scene_in, cp ? &*cp : nullptr, recorded, progress, checkpoint, ranks);
  if (ranks.any(stop_requested(checkpoint.stop))) throw Interrupted("interrupted after the r-tables");
  rep.rtable_seconds = seconds_since(t0);
  rep.threads = job.threads;
  {
    // The plan of the scene as run here (run_job planned it without its grid): the 4D grid is this job's. Every
    // rank takes part in its pilot walks; rank 0 records it.
    PlanOptions plan_options;
    plan_options.pilot_always = false;
    plan_options.force_4d = true;
    plan_options.threads = job.threads;
    plan_options.ranks = &ranks;
    job.plan = plan_effects(scene_in, plan_options, job_builds_rho_surf_table(scene, *job.model) ? &job.rho_surf : nullptr);
  }
  // The planes' layout, the same on every rank: rank 0 takes a block from every rank per exchange, and they queue
  // for its writer thread instead of holding up the exchange.
  const Brdf4DStorage storage{deflate_level, job.threads, grid4d_has_second_order(job, scene), ranks.size() + 1};
  if (checkpointed) run_on_root_shared(ranks, [&] { writer = open_brdf4d(cp->root(), axes, storage); });
  if (!ranks.is_root()) {
    stream_to_root(job, scene, axes, progress, checkpoint.stop, ranks, storage, rep);
    rep.total_seconds = seconds_since(t0);
    return rep;
  }
  job.effects.push_back("brdf4d");
  mark_second_order_outputs(job.effects, storage.second_order);
  const std::optional<SpectralBrdfScales> scales =
      wants_spectral_brdf(scene_in) ? spectral_brdf_scales(scene_in) : std::nullopt;
  RunRecord record = record_of(scene_in, job, 0.0);
  ResultContent content;
  if (scales) content.spectral_brdf = &*scales;
  if (cp) {
    stream_to_writer(*writer, rec, &*cp, job, scene, axes, progress, checkpoint.stop, ranks, storage, rep);
    writer.reset();
    rec = PlaneRecords{};
    record.wall_time_s = seconds_since(t0);
    write_result_groups(cp->root(), record, content);  // /rtable is in the checkpoint already
    cp->commit();
  } else {
    content.rtables = &job.rtables;
    if (job.spectral_rtables) content.spectral_rtables = &*job.spectral_rtables;
    content.groups = [&](const h5::Group& root) {
      PlaneRecords none;
      Brdf4DStorage single = storage;  // one process: no other rank's blocks to queue
      single.queued_blocks = 1;
      Brdf4DWriter w(root, axes, single);
      none.done.assign(axes.theta_deg.size(), 0);
      none.specular_albedo.assign(axes.theta_deg.size(), 0.0);
      none.second_order_worst.assign(axes.theta_deg.size(), 0.0);
      stream_to_writer(w, none, nullptr, job, scene, axes, progress, nullptr, ranks, storage, rep);
      record.wall_time_s = seconds_since(t0);
    };
    write_result_file(path, record, content);
  }
  rep.total_seconds = seconds_since(t0);
  return rep;
}

}  // namespace rb
