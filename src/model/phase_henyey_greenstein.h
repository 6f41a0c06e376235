#pragma once
// The Henyey-Greenstein phase function of a scatterer inside a turbid layer,
//   P(cos T; g) = (1 - g^2) / (1 + g^2 - 2 g cos T)^(3/2),
// with T the scattering angle between the direction the light travelled and the one it leaves in. Contract:
// normalised over the sphere, (1/4pi) int P dw = 1; its mean cosine is g in (-1, 1) (g > 0 forward, g < 0
// backward, g = 0 isotropic: P = 1 exactly); P > 0 and finite for |g| < 1, largest (1 + |g|) / (1 - |g|)^2.
// A one-parameter family that follows the forward peak of grains and binder films and reduces to isotropic
// scattering at g = 0 (docs/volume.md, "Single scattering").

namespace rb {

// The bound on |g| that scenes and fits accept: P's peak is at most 1.95 / 0.05^2 = 780 there.
inline constexpr double kPhaseAsymmetryMax = 0.95;

// P(cos T; g) for cos T in [-1, 1] (clamped) and |g| < 1.
double phase_henyey_greenstein(double cos_scatter, double g);

// dP/dg at (cos T, g).
double phase_henyey_greenstein_dg(double cos_scatter, double g);

}  // namespace rb
