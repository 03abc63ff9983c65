// Unit cell: closed forms for SC/BCC with Storåkers and Hertz, an independent integration of
// the Harthong law, its closed form below rho0 and the quadrature's convergence with its
// tolerance, touching densities, unloading, bad paths.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/laws/storakers.hpp"
#include "unitcell/unit_cell.hpp"

using namespace densa;
using namespace densa::unitcell;

namespace {
const double R = 0.15e-3;
const Material lead{"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"};

LawOptions law(laws::LawKind k) {
  LawOptions o;
  o.kind = k;
  return o;
}

UnitCellCurve<double> run(Lattice lat, PathKind path, laws::LawKind k, double rho_max, int n,
                          double rel_tol = 1e-10) {
  UnitCellOptions opt;
  opt.lattice = lat;
  opt.radius = R;
  opt.rel_tol = rel_tol;
  const auto p = monotone_path(path, lattice_info(lat).touching_density(), rho_max, n);
  return compact<double>(opt, p, make_law_model(law(k), lead));
}

double sphere_volume() { return 4.0 / 3.0 * std::numbers::pi * R * R * R; }
}  // namespace

TEST_CASE("Lattices start at their touching densities", "[unitcell]") {
  CHECK(lattice_info(Lattice::sc).touching_density() == Approx(std::numbers::pi / 6));
  CHECK(lattice_info(Lattice::bcc).touching_density() == Approx(0.6802).margin(1e-4));
  CHECK(lattice_info(Lattice::fcc).touching_density() == Approx(0.7405).margin(1e-4));
  for (Lattice l : {Lattice::sc, Lattice::bcc, Lattice::fcc}) {
    const auto c = run(l, PathKind::isostatic, laws::kind_of<laws::Storakers>, 0.9, 10);
    CHECK(c.points.front().rho == Approx(lattice_info(l).touching_density()).epsilon(1e-12));
    CHECK(c.points.front().pressure() == 0.0);
    CHECK(c.points.back().rho == Approx(0.9).epsilon(1e-12));
  }
}

TEST_CASE("SC isostatic Storakers equals F(2R - L)/L^2 to 1e-6", "[unitcell]") {
  const auto c = run(Lattice::sc, PathKind::isostatic, laws::kind_of<laws::Storakers>, 0.95, 50);
  for (const auto& p : c.points) {
    const double L = std::cbrt(sphere_volume() / p.rho);
    const double f = laws::storakers_loading_force(2 * R - L, R / 2, lead.sigma0, lead.m);
    const double expected = f / (L * L);
    for (int i = 0; i < 3; ++i) CHECK(p.stress[i] == Approx(expected).epsilon(1e-6).margin(1e-9));
  }
}

TEST_CASE("SC die Storakers: axial F/(2R)^2, no lateral stress", "[unitcell]") {
  const auto c = run(Lattice::sc, PathKind::die, laws::kind_of<laws::Storakers>, 0.9, 40);
  for (const auto& p : c.points) {
    const double lz = sphere_volume() / (p.rho * 4 * R * R);
    const double f = laws::storakers_loading_force(2 * R - lz, R / 2, lead.sigma0, lead.m);
    CHECK(p.stress[2] == Approx(f / (4 * R * R)).epsilon(1e-6).margin(1e-9));
    CHECK(p.stress[0] == 0.0);
    CHECK(p.stress[1] == 0.0);
  }
}

TEST_CASE("BCC isostatic Hertz equals 4F/(sqrt(3) L^2) with delta = 2R - sqrt(3)L/2",
          "[unitcell]") {
  const auto c = run(Lattice::bcc, PathKind::isostatic, laws::kind_of<laws::Hertz>, 0.75, 20);
  const double e_star = laws::effective_modulus(lead.young, lead.poisson, lead.young, lead.poisson);
  for (const auto& p : c.points) {
    const double L = std::cbrt(2 * sphere_volume() / p.rho);
    const double delta = 2 * R - std::sqrt(3.0) * L / 2;
    const double f = 4.0 / 3.0 * e_star * std::sqrt(R / 2) * std::pow(std::max(delta, 0.0), 1.5);
    CHECK(p.stress[0] == Approx(4 * f / (std::sqrt(3.0) * L * L)).epsilon(1e-9).margin(1e-6));
    CHECK(p.stress[2] == Approx(p.stress[0]).epsilon(1e-12));
  }
}

TEST_CASE("SC isostatic Harthong matches an independent trapezoid integration", "[unitcell]") {
  const auto c = run(Lattice::sc, PathKind::isostatic, laws::kind_of<laws::Harthong>, 0.95, 20);
  // Independent: h = (2R - L)/2, rho = V/L^3, F = int 2 sigma0 R S dh, fine trapezoid in L.
  const auto k = laws::HarthongCoeffs<double>::from_m(lead.m);
  auto s = [&](double L) {
    const double h = (2 * R - L) / 2, rho = sphere_volume() / (L * L * L);
    const double ex = std::max(0.0, rho - k.rho0);
    return k.a1 * std::exp(k.b1 * h / R) + k.a2 * std::exp(-k.b2 * h / R) + k.a3 * ex * ex / (1 - rho);
  };
  for (std::size_t i = 5; i < c.points.size(); i += 5) {
    const double L1 = std::cbrt(sphere_volume() / c.points[i].rho);
    const int n = 200000;
    double f = 0.0;
    for (int j = 0; j < n; ++j) {
      const double La = 2 * R + (L1 - 2 * R) * j / n, Lb = 2 * R + (L1 - 2 * R) * (j + 1) / n;
      f += 2 * lead.sigma0 * R * 0.5 * (s(La) + s(Lb)) * (La - Lb) / 2;
    }
    CHECK(c.points[i].stress[0] == Approx(f / (L1 * L1)).epsilon(1e-7));
  }
}

namespace {
// Harthong with rho0 raised above the path, so that S does not depend on rho: then each contact's
// force is the FE-cell integral in closed form, F(h) = 2 sigma0 R^2 [a1/b1 (e^(b1 x) - 1) -
// a2/b2 (e^(-b2 x) - 1)], x = h/R, h = (2R - |l|)/2.
UnitCellCurve<double> harthong_below_rho0(PathKind path, double rho_max, int n, double rel_tol) {
  LawOptions l = law(laws::kind_of<laws::Harthong>);
  l.rho0 = 0.9;
  UnitCellOptions opt;
  opt.radius = R;
  opt.rel_tol = rel_tol;
  const auto p = monotone_path(path, lattice_info(Lattice::sc).touching_density(), rho_max, n);
  return compact<double>(opt, p, make_law_model(l, lead));
}
double harthong_closed_form(double h) {
  const auto c = laws::HarthongCoeffs<double>::from_m(lead.m);
  const double x = h / R;
  return 2 * lead.sigma0 * R * R * (c.a1 / c.b1 * std::expm1(c.b1 * x) - c.a2 / c.b2 * std::expm1(-c.b2 * x));
}
// Closed-form loaded stress of an SC point below rho0: sxx for isostatic (F/L^2), szz for the
// die (F/(2R)^2, lateral edges stay 2R).
double sc_closed_form_stress(PathKind path, double rho) {
  if (path == PathKind::isostatic) {
    const double L = std::cbrt(sphere_volume() / rho);
    return harthong_closed_form((2 * R - L) / 2) / (L * L);
  }
  const double lz = sphere_volume() / (rho * 4 * R * R);
  return harthong_closed_form((2 * R - lz) / 2) / (4 * R * R);
}
// Largest relative error of the loaded stress against the closed form over a curve.
double worst_error(PathKind path, const UnitCellCurve<double>& c) {
  double worst = 0.0;
  const int axis = path == PathKind::isostatic ? 0 : 2;
  for (std::size_t i = 1; i < c.points.size(); ++i)
    worst = std::max(worst, std::abs(c.points[i].stress[axis] /
                                         sc_closed_form_stress(path, c.points[i].rho) - 1.0));
  return worst;
}
}  // namespace

TEST_CASE("SC Harthong below rho0 equals the closed-form FE-cell integral", "[unitcell][quadrature]") {
  // Few output points: the quadrature, not the output step, has to resolve the integral. At
  // rel_tol 1e-10 the Kronrod value is exact to rounding here (see the test below); a 3-point
  // Gauss value would be about 1e-10 off (a missing halving is caught by the test below).
  for (PathKind path : {PathKind::isostatic, PathKind::die}) {
    const auto c = harthong_below_rho0(path, 0.85, 3, 1e-10);
    for (std::size_t i = 1; i < c.points.size(); ++i) {
      const auto& p = c.points[i];
      if (path == PathKind::isostatic) {
        for (int a = 0; a < 3; ++a)
          CHECK(p.stress[a] == Approx(sc_closed_form_stress(path, p.rho)).epsilon(1e-12));
      } else {
        CHECK(p.stress[2] == Approx(sc_closed_form_stress(path, p.rho)).epsilon(1e-12));
        CHECK(p.stress[0] == 0.0);
        CHECK(p.stress[1] == 0.0);
      }
    }
  }
}

TEST_CASE("Harthong quadrature error follows its tolerance", "[unitcell][quadrature]") {
  // Below rho0, against the closed form: within each tolerance (stated relative to |F|), and
  // smaller for a tighter one until rounding (1e-13). The halving is driven by |K7 - G3|, the
  // error of the 3-point Gauss rule, while the value kept is the 7-point Kronrod one: it is
  // better than 1e-3 of the tolerance (here 1e-8 to 1e-6 of it; a G3 value is not).
  for (PathKind path : {PathKind::isostatic, PathKind::die}) {
    double previous = 1.0;
    long evaluations = 0;
    for (double tol : {1e-3, 1e-5, 1e-7, 1e-9}) {
      const auto c = harthong_below_rho0(path, 0.85, 2, tol);
      const double err = worst_error(path, c);
      INFO("rel_tol " << tol << ": error " << err << " after " << c.evaluations << " evaluations");
      CHECK(err <= tol);
      CHECK(err <= 1e-3 * tol);
      CHECK((err < previous || previous < 1e-13));
      CHECK(c.evaluations >= evaluations);
      previous = err;
      evaluations = c.evaluations;
    }
  }
  // Above rho0 (the published rho0 = 0.52, S grows as rho -> 1): rel_tol 1e-4 against 1e-10
  // differ by no more than 1e-4, 1e-6 by less, and tightening costs evaluations.
  for (PathKind path : {PathKind::isostatic, PathKind::die}) {
    const auto ref = run(Lattice::sc, path, laws::kind_of<laws::Harthong>, 0.95, 2, 1e-10);
    double previous = 1.0;
    long evaluations = 0;
    for (double tol : {1e-4, 1e-6}) {
      const auto c = run(Lattice::sc, path, laws::kind_of<laws::Harthong>, 0.95, 2, tol);
      REQUIRE(c.points.size() == ref.points.size());
      double worst = 0.0;
      for (std::size_t i = 1; i < c.points.size(); ++i)
        worst = std::max(worst, std::abs(c.points[i].stress[2] / ref.points[i].stress[2] - 1.0));
      INFO("rel_tol " << tol << ": differs from 1e-10 by " << worst);
      CHECK(worst <= tol);
      CHECK(worst <= 1e-3 * tol);  // the Kronrod value, as below rho0
      CHECK(worst < previous);
      CHECK(c.evaluations > evaluations);
      previous = worst;
      evaluations = c.evaluations;
    }
    CHECK(ref.evaluations > evaluations);
  }
}

TEST_CASE("Unit cell unloads elastically and reloads onto the loading curve", "[unitcell]") {
  for (laws::LawKind k : {laws::kind_of<laws::Storakers>, laws::kind_of<laws::Harthong>}) {
    const double rho0 = lattice_info(Lattice::sc).touching_density();
    const Eigen::Vector3d iso{-1, -1, -1};
    const double t1 = length_to_density(iso, rho0, 0.85), t2 = length_to_density(iso, 0.85, 0.9);
    StrainPath path{"load-unload-reload",
                    {{iso, t1, 40}, {-iso, 0.01, 10}, {iso, 0.01, 10}, {iso, t2, 20}}};
    UnitCellOptions opt;
    opt.radius = R;
    const auto c = compact<double>(opt, path, make_law_model(law(k), lead));
    const auto& peak = c.points[40];
    const auto& bottom = c.points[50];
    const auto& back = c.points[60];
    CHECK(peak.rho == Approx(0.85).epsilon(1e-12));
    CHECK(bottom.stress[0] < peak.stress[0]);
    CHECK(bottom.stress[0] >= 0.0);
    CHECK(back.stress[0] == Approx(peak.stress[0]).epsilon(1e-9));
    const auto monotone = run(Lattice::sc, PathKind::isostatic, k, 0.9, 60);
    CHECK(c.points.back().stress[0] == Approx(monotone.points.back().stress[0]).epsilon(1e-6));
    for (const auto& p : c.points) CHECK(p.stress[0] >= 0.0);
  }
}

TEST_CASE("Unit cell refuses paths it cannot model", "[unitcell]") {
  const double rho0 = lattice_info(Lattice::sc).touching_density();
  CHECK_THROWS_AS(monotone_path(PathKind::isostatic, rho0, 0.5, 10), InputError);
  CHECK_THROWS_AS(monotone_path(PathKind::isostatic, rho0, 1.0, 10), InputError);
  CHECK_THROWS_AS(monotone_path(PathKind::custom, rho0, 0.9, 10, {1, 0, 0}), InputError);
  // A manual path that runs past rho = 1 stops with a diagnostic.
  UnitCellOptions opt;
  opt.radius = R;
  const StrainPath too_far{"too far", {{{-1, -1, -1}, 0.5, 50}}};
  CHECK_THROWS_AS(compact<double>(opt, too_far, make_law_model(law(laws::kind_of<laws::Harthong>), lead)),
                  SimulationError);
  opt.radius = -1;
  CHECK_THROWS_AS(opt.validate(), InputError);
}

TEST_CASE("Second-shell images come into contact where geometry says", "[unitcell]") {
  // SC squeezed in x and y while z opens: the (1,1,0) images touch when L_x = L_y = sqrt(2) R.
  UnitCellOptions opt;
  opt.radius = R;
  const double rho0 = lattice_info(Lattice::sc).touching_density();
  const Eigen::Vector3d d{-1, -1, 1.5};
  const double t_touch = std::log(2.0 / std::sqrt(2.0));  // 2R exp(-t) = sqrt(2) R
  const double rho_touch = rho0 * std::exp(-d.sum() * t_touch);
  const auto c = compact<double>(opt, monotone_path(PathKind::custom, rho0, 0.9, 100, d),
                                 make_law_model(law(laws::kind_of<laws::Storakers>), lead));
  const auto& labels = lattice_info(Lattice::sc).labels;
  const auto k110 = std::find(labels.begin(), labels.end(), "110") - labels.begin();
  REQUIRE(k110 < static_cast<long>(labels.size()));
  for (const auto& p : c.points) {
    if (p.rho < rho_touch * (1 - 1e-9)) CHECK(p.force[k110] == 0.0);
    if (p.rho > rho_touch * (1 + 1e-3)) CHECK(p.force[k110] > 0.0);
  }
  // BCC in closed die: the (0,0,1) images touch when L_z = 2R, i.e. at rho = 0.7854.
  opt.lattice = Lattice::bcc;
  const double bcc0 = lattice_info(Lattice::bcc).touching_density();
  const auto b = compact<double>(opt, monotone_path(PathKind::die, bcc0, 0.9, 100),
                                 make_law_model(law(laws::kind_of<laws::Harthong>), lead));
  const auto& bl = lattice_info(Lattice::bcc).labels;
  const auto k001 = std::find(bl.begin(), bl.end(), "001") - bl.begin();
  REQUIRE(k001 < static_cast<long>(bl.size()));
  const double bcc_touch = bcc0 * (4.0 / std::sqrt(3.0)) / 2.0;
  for (const auto& p : b.points) {
    if (p.rho < bcc_touch * (1 - 1e-9)) CHECK(p.force[k001] == 0.0);
    if (p.rho > bcc_touch * (1 + 1e-3)) CHECK(p.force[k001] > 0.0);
  }
}

TEST_CASE("Lattice contact sets: first two shells, one of each +-pair", "[unitcell]") {
  CHECK(lattice_info(Lattice::sc).contacts.size() == 3 + 6);
  CHECK(lattice_info(Lattice::bcc).contacts.size() == 4 + 3);
  CHECK(lattice_info(Lattice::fcc).contacts.size() == 6 + 3);
}

TEST_CASE("Volume-conserving SC cell: the free radius keeps the volume, Storakers on it",
          "[unitcell][volume]") {
  // Isostatic SC below rho 0.95: six caps at L/2 that do not meet (L^2/2 > R^2), so the free
  // radius is the root of 4/3 pi R^3 - 6 pi c^2 (3R - c)/3 = 4/3 pi R0^3, c = R - L/2, found
  // here by bisection on the closed form (not the kernel); the law acts on delta = 2R - L.
  const auto model = make_law_model(law(laws::kind_of<laws::Storakers>), lead);
  UnitCellOptions opt;
  opt.radius = R;
  opt.volume_conserving = true;
  const auto c = compact<double>(opt, monotone_path(PathKind::isostatic, std::numbers::pi / 6, 0.93, 30), model);
  const double pi = std::numbers::pi;
  for (const auto& p : c.points) {
    const double L = std::cbrt(sphere_volume() / p.rho);
    auto excess = [&](double r) {
      const double cap = std::max(0.0, r - L / 2);
      return 4.0 / 3.0 * pi * r * r * r - 6.0 * pi * cap * cap * (3 * r - cap) / 3.0 - sphere_volume();
    };
    double lo = R, hi = 1.5 * R;
    for (int i = 0; i < 200; ++i) (excess(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
    const double r = 0.5 * (lo + hi);
    CHECK(p.free_radius == Approx(r / R).epsilon(1e-12));
    const double f = 2 * r - L > 0 ? laws::storakers_loading_force(2 * r - L, r / 2, lead.sigma0, lead.m) : 0.0;
    for (int i = 0; i < 3; ++i) CHECK(p.stress[i] == Approx(f / (L * L)).epsilon(1e-9).margin(1e-9));
  }
}

TEST_CASE("Volume-conserving SC die cell: the lateral contacts form by themselves", "[unitcell][volume]") {
  UnitCellOptions opt;
  opt.radius = R;
  opt.volume_conserving = true;
  const auto c = compact<double>(opt, monotone_path(PathKind::die, std::numbers::pi / 6, 0.9, 20),
                                 make_law_model(law(laws::kind_of<laws::Harthong>), lead));
  for (std::size_t i = 1; i < c.points.size(); ++i) {
    const auto& p = c.points[i];
    CHECK(p.free_radius > 1.0);
    CHECK(p.stress[0] > 0.0);
    CHECK(p.stress[0] == Approx(p.stress[1]).epsilon(1e-12));
    CHECK(p.stress[0] < p.stress[2]);
  }
  // With no fraction of the cut-off volume moved out, the sphere stays rigid: no lateral stress.
  opt.surface_fraction = 0.0;
  const auto rigid = compact<double>(opt, monotone_path(PathKind::die, std::numbers::pi / 6, 0.9, 20),
                                     make_law_model(law(laws::kind_of<laws::Harthong>), lead));
  CHECK(rigid.points.back().stress[0] == 0.0);
}
