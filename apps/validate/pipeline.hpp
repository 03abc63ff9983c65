#pragma once
// `densa validate` as a pipeline: FE references -> per-material fit -> DEM compactions of random
// packings (seeds x {isostatic, die} x {Storåkers, published, fitted Harthong}) and of SC, BCC,
// FCC lattice blocks -> a ValidationReport. No markdown here (render.hpp does that).
#include "apps/validate/options.hpp"
#include "apps/validate/report.hpp"
#include "unitcell/lattice.hpp"

namespace densa::apps::validate {

// Validates the options, creates options.out and writes there what later runs read back: the
// fitted coefficients (coeffs.json) and the packings (packing_<count>_seed<n>.txt, kept when
// present). Progress on stderr. Throws InputError for bad options or references,
// SimulationError when a compaction goes unstable.
ValidationReport run_validation(const ValidationOptions& opt);

// The pieces densa calibrate shares:
// a DEM run's curve as the reports plot it (stresses in MPa);
DemCurve dem_curve(const engine::CompactionResult& r);
// seed `seed`'s random packing (count spheres of radius_mm in a cubic box of box_mm, six
// walls), written once to folder/packing_<count>_seed<seed>.txt for reruns;
std::pair<Packing, std::string> seed_packing(int count, double radius_mm, double box_mm, int seed,
                                             const std::string& folder, const io::Meta& prov);
// a periodic block of the lattice compacted isostatically by the DEM to rho_max against the
// exact unit cell at the DEM's own densities (a lattice held by symmetry alone must follow it).
LatticeCheck check_lattice(unitcell::Lattice lat, const LawOptions& law, const Material& material,
                           double radius_mm, double rho_max);

// Mean, min and max of the finite values: the seeds whose curve reached the density (NaN).
Spread spread(const std::vector<double>& values);

}  // namespace densa::apps::validate
