#include "model/volume_lobe.h"

#include <sstream>

#include "model/volume_rough_diffuse.h"
#include "model/volume_single_scattering.h"

namespace rb {

double VolumeLobe::factor(Vec3 w_i, Vec3 w_o) const {
  if (is_lambertian()) return 1.0;
  const double base = type == VolumeLobeType::rough_diffuse ? rough_diffuse_lobe(w_i, w_o, roughness) : 1.0;
  if (single_scattering == 0.0) return base;
  return (1.0 - single_scattering) * base + single_scattering * single_scattering_lobe(w_i, w_o, phase_asymmetry);
}

double VolumeLobe::albedo(double cos_theta1) const {
  if (is_lambertian()) return 1.0;
  const double base = type == VolumeLobeType::rough_diffuse ? rough_diffuse_albedo(cos_theta1, roughness) : 1.0;
  if (single_scattering == 0.0) return base;
  return (1.0 - single_scattering) * base + single_scattering * single_scattering_albedo(cos_theta1, phase_asymmetry);
}

std::string volume_lobe_name(VolumeLobeType t) { return t == VolumeLobeType::rough_diffuse ? "rough_diffuse" : "lambertian"; }

std::optional<VolumeLobeType> volume_lobe_from_name(const std::string& name) {
  if (name == "lambertian") return VolumeLobeType::lambertian;
  if (name == "rough_diffuse") return VolumeLobeType::rough_diffuse;
  return std::nullopt;
}

std::string volume_lobe_description(const VolumeLobe& lobe) {
  std::ostringstream os;
  os.precision(17);
  os << "{\"type\":\"" << volume_lobe_name(lobe.type) << "\"";
  if (lobe.type == VolumeLobeType::rough_diffuse) os << ",\"roughness\":" << lobe.roughness;
  if (lobe.single_scattering != 0.0) os << ",\"single_scattering\":" << lobe.single_scattering;
  if (lobe.phase_asymmetry != 0.0) os << ",\"phase_asymmetry\":" << lobe.phase_asymmetry;
  os << "}";
  return os.str();
}

}  // namespace rb
