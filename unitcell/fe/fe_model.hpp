#pragma once
// The FE unit cell's inputs and geometry, shared by the deck, the solver run and the
// post-processing: the options, one converged increment, and where the faces are at a step
// time. FE model units: mm, N, MPa (the increments are in SI).
#include <array>
#include <string>

#include "dem/common/material.hpp"
#include "unitcell/strain_path.hpp"

namespace densa::unitcell::fe {

struct FeOptions {
  Material material;
  PathKind path = PathKind::isostatic;  // isostatic or die
  double rho_max = 0.97;        // target density; the solver may stop before
  double radius_mm = 0.15;      // sphere radius
  double mesh_fraction = 0.125; // element size / R
  // Contact refinement (--contact-mesh-size): element size / R within contact_zone R of the
  // three contact points, growing linearly to mesh_fraction over the further contact_grading R.
  // contact_mesh_fraction 0: uniform mesh (zone and grading unused).
  double contact_mesh_fraction = 0.0;
  double contact_zone = 0.0;    // x R
  double contact_grading = 0.5; // x R
  double penalty_factor = 10.0; // contact slope K = factor * E / contact_element_size() [MPa/mm]
  double block_factor = 1000.0; // block modulus / E
  double initial_increment = 0.002, min_increment = 1e-7, max_increment = 0.01;  // of the step
  int hardening_points = 40;    // rows of the *PLASTIC table
  double max_strain = 5.0;      // last total strain of the table
  int threads = 2;              // CalculiX threads
  std::string work_dir = "fe-work";
  std::string ccx = "ccx";
  std::string mesher;           // the densa-mesh program; empty: next to the running executable

  bool graded() const { return contact_mesh_fraction > 0; }
  // Element size / R where the sphere touches the faces: the contact size when graded.
  double contact_element_fraction() const { return graded() ? contact_mesh_fraction : mesh_fraction; }
  void validate() const;  // names the field and the allowed range
  // Every input that changes the result, as one line of text (recorded with a finished run and
  // compared before it is reused); `solver` is the solver's version line.
  std::string cache_inputs(const std::string& solver) const;
  // Hash of cache_inputs: the run's folder under work_dir.
  std::string cache_key(const std::string& solver) const;
};

struct FeIncrement {
  double time;                 // step time in (0, 1]
  double rho;                  // relative density of the cell
  double sxx, syy, szz;        // [Pa], compression positive
  double fx, fy, fz;           // full-sphere face forces [N]
};

// The largest increment, as a fraction of the step, when none is given: the closed die needs
// smaller steps than the isostatic path to converge.
inline double default_max_increment(PathKind path) { return path == PathKind::isostatic ? 0.02 : 0.005; }

double sphere_volume(double r);
// Face displacements [mm] at the end of the step (t = 1), per axis.
std::array<double, 3> final_displacements(const FeOptions& o);
// Relative density at step time t (linear in t), and the amplitude of the face displacement
// (fraction of final_displacements) that gives it.
double density_at(const FeOptions& o, double t);
double amplitude_at(const FeOptions& o, double t);

}  // namespace densa::unitcell::fe
