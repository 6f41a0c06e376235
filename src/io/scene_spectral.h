#pragma once
// Spectral inputs of a scene (issue 4, item 4): surface.alpha_v, surface.n and surface.k as spectra, and
// lighting.source.
//
// surface.alpha_v may be a number or {"wavelength_nm": [...], "value": [...]}. A spectrum is reduced to the
// photometric effective amplitude alpha_v,eff = sum alpha_v S V / sum S V (model/photometry.h) for the light
// source lighting.source: "A" (default; CIE illuminant A, Planck at 2856 K), "equal_energy", or a tabulated
// spectrum. The volume term is linear in alpha_v, so every photometric result with alpha_v,eff is exact.
//
// surface.n and surface.k (the complex index n + i k of metals or metal-coated aggregates) may be spectra of the
// same form. Nothing is linear in them: the photometric table is then sum r(lambda) S V / sum S V, evaluated
// from the model at a few wavelengths (plan/spectral_job.h). Scene::surface.ior holds their photometric averages
// as a representative value for /surface; no result uses it.
//
// When nothing is spectral nothing spectral is computed and lighting.source is ignored: scene_is_spectral() is
// the one test for that (the planner and the writers ask it).
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "model/photometry.h"

namespace rb {

struct Scene;

// The spectral inputs of a scene; only the spectral ones are set.
struct SpectralSurface {
  std::optional<Spectrum> n, k, alpha_v;
  Spectrum source;  // lighting.source (illuminant A by default)
  bool index_is_spectral() const { return n.has_value() || k.has_value(); }
};

// True if anything in the scene is a spectrum (alpha_v, n or k): then, and only then, spectral work is done
// and "spectral" is listed among the provenance's effects.
bool scene_is_spectral(const Scene& scene);
// True if surface.n or surface.k is a spectrum: the model must be evaluated per wavelength.
bool scene_has_spectral_index(const Scene& scene);

// The spectral inputs of a scene JSON (valid against the schema), or null if nothing is spectral. Throws
// SceneError naming the field (e.g. "scene.json: surface.n.value[3]") for what the schema does not say:
// lengths, order, wavelengths in [300, 2500] nm, n >= 1, k >= 0, alpha_v in [0, 1], finite values.
std::shared_ptr<const SpectralSurface> scene_spectral_surface(const nlohmann::json& scene_json,
                                                             const std::string& origin);

// The light source of a scene (its lighting.source, default illuminant A).
Spectrum scene_light_source(const nlohmann::json& scene_json, const std::string& origin);

// alpha_v of a scene JSON (already valid against the schema): the number, or the photometric average of the
// spectrum. `spectrum` (optional) receives the alpha_v spectrum when there is one. Throws SceneError naming the
// field when a spectrum is malformed in a way the schema cannot say (lengths, order).
double scene_alpha_v(const nlohmann::json& scene_json, const std::string& origin,
                     std::optional<Spectrum>* spectrum = nullptr);

}  // namespace rb
