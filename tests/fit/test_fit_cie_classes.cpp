// The fitted r-tables of the CIE standard tables R1-R4 must land in the S1 class of the table they were fitted
// to (docs/conventions.md class limits; the published S1 of R1..R4 are 0.25, 0.58, 1.11, 1.55). The truth is the
// class of the standard table, i.e. of the published S1.
//
// KNOWN LIMITATION (reported in tables/fit-quality.md): the first-order Gaussian model cannot produce the narrow,
// strong forward peak at large tan(gamma) of the specular classes together with their level at tan(gamma) = 0,
// so its best fits of R3 and R4 have S1 about half the measured value and fall one class low. Those two cases
// are marked may_fail: they document the shortfall. The two-texture slope model (below) gets all four right.
#include <doctest/doctest.h>

#include <filesystem>

#include "fit/fit_rtable.h"
#include "integrate/road_integrals.h"
#include "io_in/rtable_formats.h"
#include "test_support.h"

using namespace rb;

namespace {
void check_class(const char* name, const char* expected_class, double published_s1) {
  const MeasuredTable t = read_rtable_csv(rbtest::cie_rtable_path(name));
  FitOptions o;
  o.threads = 2;
  const FitResult f = fit_rtable(t, o);
  INFO(format_fit_report(f));
  // The measured table itself is in its class (sanity of the data and of the integrals).
  CHECK(class_R_from_S1(f.tables[0].measured_integrals.S1) == expected_class);
  CHECK(f.tables[0].measured_integrals.S1 == doctest::Approx(published_s1).epsilon(0.05));
  CHECK(f.tables[0].fitted_integrals.class_R == expected_class);
}
}  // namespace

TEST_CASE("Gaussian fit of R1 is class R1") { check_class("R1", "R1", 0.25); }
TEST_CASE("Gaussian fit of R2 is class R2") { check_class("R2", "R2", 0.58); }
TEST_CASE("Gaussian fit of R3 is class R3" * doctest::may_fail()) { check_class("R3", "R3", 1.11); }
TEST_CASE("Gaussian fit of R4 is class R4" * doctest::may_fail()) { check_class("R4", "R4", 1.55); }

// The best non-Gaussian slope model of the fit (two Gaussian textures, tables/fit-quality.md) follows the classes.
namespace {
void check_class_two(const char* name, const char* expected_class) {
  const MeasuredTable t = read_rtable_csv(rbtest::cie_rtable_path(name));
  FitOptions o;
  o.threads = 2;
  o.slope_model = "two_gaussians";
  const FitResult f = fit_rtable(t, o);
  INFO(format_fit_report(f));
  CHECK(f.tables[0].fitted_integrals.class_R == expected_class);
}
}  // namespace

TEST_CASE("two-texture fit of R1 is class R1") { check_class_two("R1", "R1"); }
TEST_CASE("two-texture fit of R2 is class R2") { check_class_two("R2", "R2"); }
TEST_CASE("two-texture fit of R3 is class R3") { check_class_two("R3", "R3"); }
TEST_CASE("two-texture fit of R4 is class R4") { check_class_two("R4", "R4"); }

// The learned recipe of the shipped fits (scripts/make-tables.sh): a learned density with the rough-diffuse volume
// lobe, S1 weighted. Truth: the R and C class of the published S1 of each standard table, and that S1 itself
// (measured S1 from the table, compared within the 5 % target).
namespace {
void check_class_learned(const char* name, const char* class_r, const char* class_c) {
  const MeasuredTable t = read_rtable_csv(rbtest::cie_rtable_path(name));
  FitOptions o;
  o.threads = 2;
  o.slope_model = "tabulated";
  o.volume = VolumeLobeType::rough_diffuse;
  o.shadowing = ShadowingCombination::smith_height_correlated;
  o.index_prior_mean = 1.6;
  o.index_prior_sigma = 0.05;
  o.weight_s1 = 10.0;
  const FitResult f = fit_rtable(t, o);
  INFO(format_fit_report(f, true));
  const FitTableReport& r = f.tables[0];
  CHECK(r.fitted_integrals.class_R == class_r);
  CHECK(r.fitted_integrals.class_C == class_c);
  CHECK(r.fitted_integrals.S1 == doctest::Approx(r.measured_integrals.S1).epsilon(0.05));
}
}  // namespace

TEST_CASE("learned fit of R1 is class R1/C1") { check_class_learned("R1", "R1", "C1"); }
TEST_CASE("learned fit of R2 is class R2/C2") { check_class_learned("R2", "R2", "C2"); }
TEST_CASE("learned fit of R3 is class R3/C2") { check_class_learned("R3", "R3", "C2"); }
TEST_CASE("learned fit of R4 is class R4/C2") { check_class_learned("R4", "R4", "C2"); }
TEST_CASE("learned fit of C1 is class R1/C1") { check_class_learned("C1", "R1", "C1"); }
TEST_CASE("learned fit of C2 is class R3/C2") { check_class_learned("C2", "R3", "C2"); }
