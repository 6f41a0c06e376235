#include "plan/grid4d_job.h"

#include <chrono>
#include <filesystem>
#include <memory>
#include <omp.h>
#include <optional>

#include "grids/brdf_grid4d.h"
#include "grids/interrupt.h"
#include "io/brdf4d_file.h"
#include "io/result_file.h"
#include "io/brdf_spectral.h"
#include "io/rtable_spectral.h"
#include "model/geometry.h"
#include "plan/effect_plan.h"

namespace rb {

bool needs_4d_grid(const Scene& scene) { return scene.slopes && !scene.slopes->is_isotropic(); }

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The plane records of a checkpoint (/checkpoint/brdf4d): which theta_i planes are in /brdf4d, and their
// specular albedo (the writer's finish() needs it for every plane, also those of an earlier run).
struct PlaneRecords {
  std::vector<std::uint8_t> done;
  std::vector<double> specular_albedo;
  h5::Dataset done_ds, spec_ds;
};

// Creates /brdf4d (or reopens it when resuming) and, with a checkpoint, its plane records; marks it ready.
std::unique_ptr<Brdf4DWriter> open_writer(const h5::Group& root, const Axes4D& axes, const Brdf4DStorage& storage,
                                          CheckpointFile* cp, PlaneRecords& rec) {
  const std::size_t nt = axes.theta_deg.size();
  rec.done.assign(nt, 0);
  rec.specular_albedo.assign(nt, 0.0);
  if (cp && cp->resumed()) {
    // A run killed while writing its final groups may have left some: they are written again. The r-tables stay
    // if they were recorded as complete (see run_grid4d_job).
    const h5::Group st = cp->state();
    if (st.has_attribute("rtables_done") && st.read_int64_attribute("rtables_done") == 1)
      cp->clear_results({"brdf4d", "rtable"});
    else
      cp->clear_results({"brdf4d"});
    for (const char* name : {"brdf4d/rho_surf", "brdf4d/specular_albedo"})
      if (root.exists(name)) root.remove(name);
    auto writer = std::make_unique<Brdf4DWriter>(Brdf4DWriter::Reopen{}, root, axes, storage);
    rec.done_ds = st.open_dataset("brdf4d/planes_done");
    rec.spec_ds = st.open_dataset("brdf4d/specular_albedo");
    if (rec.done_ds.size() != nt || rec.spec_ds.size() != nt)
      throw h5::Error("checkpoint " + rec.done_ds.path() + " does not match the grid's axes");
    const std::vector<double> done = rec.done_ds.read_doubles();
    rec.done.assign(done.begin(), done.end());
    rec.specular_albedo = rec.spec_ds.read_doubles();
    return writer;
  }
  auto writer = std::make_unique<Brdf4DWriter>(root, axes, storage);
  if (cp) {
    // Written whole now: later writes change raw data only.
    const h5::Group g = cp->state().create_group("brdf4d");
    rec.done_ds = h5::write_dataset(g, "planes_done", {nt}, rec.done.data());
    rec.spec_ds = h5::write_dataset(g, "specular_albedo", {nt}, rec.specular_albedo.data());
    cp->mark_ready();
  }
  return writer;
}

// The grid into the writer's group: planes not yet recorded are computed and written (and recorded), then
// rho_surf and the specular albedo.
void stream_grid(Brdf4DWriter& writer, PlaneRecords& rec, const JobResult& job, const Scene& scene,
                 const Axes4D& axes, const ProgressFn& progress, CheckpointFile* cp, const std::atomic<bool>* stop,
                 Grid4DJobReport& rep) {
  const auto tg = std::chrono::steady_clock::now();
  const hsize_t nt = axes.theta_deg.size();
  const auto tr = std::chrono::steady_clock::now();
  // The r-tables' rho_surf table (built whenever there is a volume term) serves the grid too, within its
  // tolerance; without a volume term rho_surf is only reported, integrated on the axes.
  const bool table_ready = job.rho_surf.depends_on_azimuth() && job.rho_surf.tolerance() <= scene.tolerance;
  const RhoSurfOnAxes rho = table_ready ? rho_surf_on_axes(job.rho_surf, axes)
                                        : rho_surf_on_axes(*job.model, axes, scene.tolerance, job.threads);
  rep.rho_seconds = since(tr);
  if (stop_requested(stop)) throw Interrupted("interrupted before the 4D grid");
  for (std::uint8_t d : rec.done) rep.planes_resumed += d != 0;
  const Grid4DStats st = compute_brdf_grid4d(
      *job.model, axes, scene.tolerance, job.threads,
      [&](const Plane4D& plane) {
        const std::size_t i = plane.theta_i_index;
        rec.specular_albedo[i] = plane.specular_albedo[0];
        if (!cp || !plane.last_of_plane) {  // a plane in blocks is recorded with its last block
          writer.write_plane(plane);
          return;
        }
        // The plane's chunks and its albedo on disk first, then its flag (io/checkpoint_file.h), on the writer's
        // thread after the chunks; it gets copies of the records as they stand with this plane in them.
        rec.done[i] = 1;
        writer.write_plane(plane, [&rec, cp, nt, spec = rec.specular_albedo, done = rec.done] {
          rec.spec_ds.write_slab({0}, {nt}, spec.data());
          cp->flush();
          rec.done_ds.write_slab({0}, {nt}, done.data());
          cp->flush();
        });
        if (stop_requested(stop)) {
          writer.wait();  // the plane and its flag are on disk before the run stops
          throw Interrupted("4D grid interrupted");
        }
      },
      progress ? [&](double f) { progress("brdf4d", f); } : std::function<void(double)>{}, false, &rho,
      cp ? std::function<bool(std::size_t)>([&](std::size_t i) { return rec.done[i] != 0; })
         : std::function<bool(std::size_t)>{});
  writer.finish(rho, rec.specular_albedo);
  rep.compute_seconds = st.compute_seconds;
  rep.write_seconds = st.sink_seconds;
  rep.rho_evaluations = st.rho_evaluations;
  rep.fast_kernel = st.fast_kernel;
  rep.lobes_computed = st.lobes_computed;
  rep.blocks_per_plane = st.blocks_per_plane;
  rep.raw_bytes = writer.raw_bytes();
  rep.stored_bytes = writer.stored_bytes();
  rep.grid_seconds = since(tg);
}

}  // namespace

Grid4DJobReport run_grid4d_job(const Scene& scene_in, const std::string& path, int deflate_level,
                               const ProgressFn& progress, const CheckpointRequest& checkpoint) {
  const auto t0 = std::chrono::steady_clock::now();
  Scene scene = scene_in;
  const BrdfRequest request = scene.brdf ? *scene.brdf : BrdfRequest{};
  scene.brdf.reset();  // run_job computes the r-tables only
  const Axes4D axes = uniform_axes_4d(request.theta_step_deg, request.phi_step_deg);
  Grid4DJobReport rep;
  rep.n_theta = axes.theta_deg.size();
  rep.n_phi = axes.phi_deg.size();
  rep.cells = axes.cells();

  // With a checkpoint: open it (or refuse) before any computation, and set up /brdf4d in it at once.
  // Declared in this order so that they are destroyed in reverse: the writer stores planes on its own thread,
  // with `rec` and the checkpoint in use there, and its destructor waits for that thread; whatever ends the run
  // early, the records and the file outlive it.
  std::optional<CheckpointFile> cp;
  PlaneRecords rec;
  std::unique_ptr<Brdf4DWriter> writer;
  const int threads_hint = scene.threads > 0 ? scene.threads : 0;
  if (checkpoint.enabled) {
    cp.emplace(path, checkpoint.fingerprint, scene_in.source.dump(), checkpoint.policy, checkpoint.note,
               [&axes, file = checkpoint_path_of(path)](const h5::Group& root) -> std::string {
                 // The chunks of the planes recorded as written, and every chunk in the index, are in the file.
                 if (!root.exists("checkpoint/brdf4d/planes_done")) return "";
                 const std::vector<double> done = root.open_dataset("checkpoint/brdf4d/planes_done").read_doubles();
                 return check_brdf4d_chunks(root, axes, std::vector<std::uint8_t>(done.begin(), done.end()),
                                            std::filesystem::file_size(file));
               });
    writer = open_writer(cp->root(), axes, Brdf4DStorage{deflate_level, threads_hint}, &*cp, rec);
  }

  // The r-tables. A checkpoint keeps them once written (their exact Q0/Qd integrals and, with second order, their
  // random walks are the costly part): a resumed run then rebuilds only the model and the rho_surf table.
  JobResult job;
  const bool rtables_kept = cp && cp->resumed() && cp->state().has_attribute("rtables_done") &&
                            cp->state().read_int64_attribute("rtables_done") == 1;
  if (rtables_kept) {
    job.model = make_model(scene);
    job.threads = scene.threads > 0 ? scene.threads : omp_get_max_threads();
    omp_set_num_threads(job.threads);
    job.effects = nlohmann::json::parse(cp->state().read_string_attribute("effects")).get<std::vector<std::string>>();
    // The grid (and the plan) take rho_surf from the table that run_job builds: rebuild it under the same condition
    // (it is deterministic), so that a resumed grid equals an uninterrupted one bit for bit.
    if (job_builds_rho_surf_table(scene, *job.model))
      job.rho_surf = RhoSurfTable(*job.model, scene.tolerance);
  } else {
    job = run_job(scene, progress, JobCheckpoint{nullptr, checkpoint.stop});
    if (cp) {
      // The tables first (flush), then the record that they are complete (flush).
      write_rtable_group(cp->root(), scene_in, job.rtables);
      if (wants_spectral_rtable(scene_in)) write_spectral_rtables(cp->root(), scene_in, job.rtables);
      cp->flush();
      const h5::Group st = cp->state();
      st.set_attribute("effects", nlohmann::json(job.effects).dump());
      st.set_attribute("rtables_done", std::int64_t{1});
      cp->flush();
    }
  }
  if (stop_requested(checkpoint.stop)) throw Interrupted("interrupted after the r-tables");
  rep.rtable_seconds = since(t0);
  rep.threads = job.threads;
  std::vector<std::string> effects = job.effects;
  effects.push_back("brdf4d");
  Provenance prov{effects, scene.tolerance, job.threads, 0.0};
  {
    // The plan of the scene as run here (run_job planned it without its grid): the 4D grid is this job's.
    PlanOptions plan_options;
    plan_options.pilot_always = false;
    plan_options.force_4d = true;
    plan_options.threads = job.threads;
    const bool have_rho = job_builds_rho_surf_table(scene, *job.model);
    Scene planned = scene_in;
    planned.brdf = request;
    record_plan(plan_effects(planned, plan_options, have_rho ? &job.rho_surf : nullptr), prov);
  }
  if (cp) {
    stream_grid(*writer, rec, job, scene, axes, progress, &*cp, checkpoint.stop, rep);
    writer.reset();
    rec = PlaneRecords{};
    prov.wall_time_s = since(t0);
    // /rtable is in the checkpoint already: the remaining groups.
    write_result_groups(cp->root(), scene_in, *job.model, {}, nullptr, prov, {});
    if (wants_spectral_brdf(scene_in)) write_spectral_brdf(cp->root(), scene_in, "brdf4d");
    cp->commit();
  } else {
    write_result_file(path, scene_in, *job.model, job.rtables, nullptr, prov, [&](const h5::Group& root) {
      if (wants_spectral_rtable(scene_in)) write_spectral_rtables(root, scene_in, job.rtables);
      PlaneRecords none;
      Brdf4DWriter w(root, axes, Brdf4DStorage{deflate_level, job.threads});
      none.done.assign(axes.theta_deg.size(), 0);
      none.specular_albedo.assign(axes.theta_deg.size(), 0.0);
      stream_grid(w, none, job, scene, axes, progress, nullptr, nullptr, rep);
      if (wants_spectral_brdf(scene_in)) write_spectral_brdf(root, scene_in, "brdf4d");
      prov.wall_time_s = since(t0);
    });
  }
  rep.total_seconds = since(t0);
  return rep;
}

}  // namespace rb
