#pragma once
// The angular distribution of the volume term of eq. (1), q_volume = alpha_v (1 - rho_surf(theta1))
// (1 - rho_surf(theta2)) L(w_i, w_o) / pi, with
//   L = (1 - t) L_base + t L_single,
// L_base = 1 the paper's Lambertian volume term (the default) or rough_diffuse, the backscattering lobe of
// model/volume_rough_diffuse.h with its own roughness (L = 1 exactly at roughness 0), and L_single the
// single-scattering lobe of model/volume_single_scattering.h with its share t in [0, 1] (default 0) and its phase
// function's asymmetry g in [-0.95, 0.95] (default 0, isotropic scatterers). Every lobe is
// reciprocal, >= 0 and has a directional albedo (1/pi) int L cos2 dw2 <= 1, and so has their mixture: the volume
// term keeps the energy that the surface terms leave, alpha_v (1 - rho_surf(theta1)) at most (docs/volume.md).
#include <optional>
#include <string>

#include "model/vec3.h"

namespace rb {

enum class VolumeLobeType { lambertian, rough_diffuse };

struct VolumeLobe {
  VolumeLobeType type = VolumeLobeType::lambertian;
  double roughness = 0.0;          // rough_diffuse: sigma in [0, 1]; unused for lambertian
  double single_scattering = 0.0;  // t in [0, 1]: the share of the single-scattering lobe
  double phase_asymmetry = 0.0;    // g: the mean cosine of the single scatterers' phase function

  // True when L = 1 for every pair of directions (the volume term is then separable in theta1, theta2).
  bool is_lambertian() const {
    return (type == VolumeLobeType::lambertian || roughness == 0.0) && single_scattering == 0.0;
  }
  // L(w_i, w_o), unit directions with z >= 0.
  double factor(Vec3 w_i, Vec3 w_o) const;
  // (1/pi) int L(w_i, w_o) cos2 dw2 for cos(theta1).
  double albedo(double cos_theta1) const;
};

std::string volume_lobe_name(VolumeLobeType t);
std::optional<VolumeLobeType> volume_lobe_from_name(const std::string& name);

// The lobe as a JSON-like text in the scene's keys, e.g. {"type":"rough_diffuse","roughness":0.25} (and
// "single_scattering" and "phase_asymmetry" when they are not 0).
std::string volume_lobe_description(const VolumeLobe& lobe);

}  // namespace rb
