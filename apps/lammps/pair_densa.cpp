#include "apps/lammps/pair_densa.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <array>
#include <type_traits>
#include <vector>

#include <Eigen/Geometry>  // the torques' cross products
#include <mpi.h>


#include "apps/common_options.hpp"
#include "apps/lammps/fix_densa_history.hpp"
#include "dem/laws/registry.hpp"
#include "dem/laws/tangential.hpp"
#include "dem/voronoi/voronoi.hpp"

namespace densa::apps::lammps {

namespace {
constexpr double kPi = 3.14159265358979323846;

constexpr int kTangentialDoubles = sizeof(laws::TangentialState<double>) / sizeof(double);

template <class L>
constexpr int state_doubles() {
  using State = typename L::template State<double>;
  if constexpr (std::is_empty_v<State>)
    return 0;
  else
    return static_cast<int>(sizeof(State) / sizeof(double));
}

double number(LAMMPS_NS::Error* error, const char* where, const std::string& key, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    error->all(FLERR, fmt::format("{}: {} = '{}' is not a number", where, key, text));
  return v;
}
}  // namespace

LAMMPS_NS::Pair* create_pair_densa(LAMMPS_NS::LAMMPS* lmp) { return new PairDensa(lmp); }

PairDensa::PairDensa(LAMMPS_NS::LAMMPS* l) : Pair(l) {
  single_enable = 0;
  restartinfo = 0;
  one_coeff = 1;              // one material for every type pair
  no_virial_fdotr_compute = 1;  // newton off: the virial is tallied per pair
  finitecutflag = 1;
}

PairDensa::~PairDensa() {
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

void PairDensa::allocate() {
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) setflag[i][j] = 0;
}

// pair_style densa LAW [every K] [ghost_diameters G] [max_contacts N]
void PairDensa::settings(int narg, char** arg) {
  if (narg < 1)
    error->all(FLERR, fmt::format("pair_style densa: give the law (one of {})", laws::law_names()));
  law_name_ = arg[0];
  const auto kind = laws::law_from_name(law_name_);
  if (!kind)
    error->all(FLERR, fmt::format("pair_style densa: unknown law '{}' (laws: {})", law_name_, laws::law_names()));
  kind_ = *kind;
  reads_rho_ = laws::law_info(kind_).reads_rho;
  every_ = 0;
  for (int k = 1; k < narg; k += 2) {
    const std::string key = arg[k];
    if (k + 1 >= narg) error->all(FLERR, fmt::format("pair_style densa: keyword '{}' needs a value", key));
    const char* value = arg[k + 1];
    if (key == "every") {
      every_ = LAMMPS_NS::utils::inumeric(FLERR, value, false, lmp);
      if (every_ < 1) error->all(FLERR, fmt::format("pair_style densa: every = {} must be >= 1", every_));
    } else if (key == "ghost_diameters") {
      ghost_diameters_ = LAMMPS_NS::utils::numeric(FLERR, value, false, lmp);
      if (!(ghost_diameters_ >= 1.0 && ghost_diameters_ <= 10.0))
        error->all(FLERR, fmt::format("pair_style densa: ghost_diameters = {} must be in [1, 10]", ghost_diameters_));
    } else if (key == "max_contacts") {
      max_contacts_ = LAMMPS_NS::utils::inumeric(FLERR, value, false, lmp);
      if (max_contacts_ < 1 || max_contacts_ > 1000)
        error->all(FLERR, fmt::format("pair_style densa: max_contacts = {} must be in [1, 1000]", max_contacts_));
    } else {
      error->all(FLERR, fmt::format("pair_style densa: unknown keyword '{}' (every, ghost_diameters, max_contacts)", key));
    }
  }
  if (reads_rho_ && every_ == 0)
    error->all(FLERR, fmt::format("pair_style densa {}: the law reads the local solid fraction: give "
                                  "`every K`, the steps between two tessellations of the power "
                                  "(radical) Voronoi cells",
                                  law_name_));
  if (!reads_rho_ && every_ > 0)
    error->warning(FLERR, fmt::format("pair_style densa {}: the law does not read rho; every {} is not used",
                                      law_name_, every_));
  coeff_set_ = false;
}

// pair_coeff * * [material NAME] [materials FILE] [sigma0_MPa X] ...: the keywords are densa
// compact's options without their dashes, resolved by the same code (apps/common_options.hpp).
void PairDensa::coeff(int narg, char** arg) {
  if (!allocated) allocate();
  if (narg < 2 || (narg - 2) % 2 != 0)
    error->all(FLERR, std::string("pair_coeff densa: give `* *` then keyword value pairs (material, materials, "
                      "sigma0_MPa, m, E_GPa, nu, density, coeffs, h_convention, rho0, rho_cap, law_param, friction)"));
  int ilo, ihi, jlo, jhi;
  LAMMPS_NS::utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  LAMMPS_NS::utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  MaterialArgs ma;
  LawArgs la;
  la.law = law_name_;
  double mu = 0.0;
  const char* where = "pair_coeff densa";
  for (int k = 2; k < narg; k += 2) {
    const std::string key = arg[k];
    const char* v = arg[k + 1];
    if (key == "material") ma.name = v;
    else if (key == "materials") ma.file = v;
    else if (key == "sigma0_MPa") ma.sigma0_mpa = number(error, where, key, v);
    else if (key == "m") ma.m = number(error, where, key, v);
    else if (key == "E_GPa") ma.e_gpa = number(error, where, key, v);
    else if (key == "nu") ma.nu = number(error, where, key, v);
    else if (key == "density") ma.density = number(error, where, key, v);
    else if (key == "coeffs") la.coeffs_file = v;
    else if (key == "h_convention") la.h_convention = std::string(v);
    else if (key == "rho0") la.rho0 = number(error, where, key, v);
    else if (key == "rho_cap") la.rho_cap = number(error, where, key, v);
    else if (key == "law_param") la.law_params.emplace_back(v);
    else if (key == "friction") mu = number(error, where, key, v);
    else
      error->all(FLERR, fmt::format("{}: unknown keyword '{}' (material, materials, sigma0_MPa, m, E_GPa, nu, "
                        "density, coeffs, h_convention, rho0, rho_cap, law_param, friction)", where, key));
  }
  try {
    material_ = resolve_material(ma);
    law_ = resolve_law(la, &ma);
    if (law_.volume_conserving)
      throw InputError("volume-conserving particles are not supported on LAMMPS");
    model_ = std::make_unique<LawModel<double>>(make_law_model(law_, material_));
    g_star_ = laws::effective_shear_modulus(material_.young, material_.poisson, material_.young, material_.poisson);
    if (!(std::isfinite(mu) && mu >= 0.0 && mu <= 2.0))
      throw InputError(fmt::format("friction = {} is outside the allowed range [0, 2]", mu));
    laws::TangentialParams<double>{mu, g_star_}.validate();
    mu_ = mu;
  } catch (const std::exception& e) {
    // Densa's message names the CLI option (--material ...): the keyword without its dashes.
    error->all(FLERR, fmt::format("{}: {} (the keywords are densa compact's options without '--')", where, e.what()));
  }
  for (int i = ilo; i <= ihi; ++i)
    for (int j = std::max(jlo, i); j <= jhi; ++j) setflag[i][j] = 1;
  coeff_set_ = true;
}

void PairDensa::init_style() {
  if (!atom->radius_flag) error->all(FLERR, std::string("pair densa needs atom_style sphere (a radius per atom)"));
  if (force->newton_pair)
    error->all(FLERR, std::string("pair densa needs `newton off`: each rank keeps the contact history of its "
                      "own atoms (a contact across ranks is evaluated on both)"));
  if (std::strcmp(update->unit_style, "si") != 0)
    error->all(FLERR, std::string("pair densa: Densa's laws and materials are in SI: use `units si`"));
  if (domain->triclinic) error->all(FLERR, std::string("pair densa: a triclinic box is not supported"));
  if (!coeff_set_ || !model_) error->all(FLERR, std::string("pair densa: no pair_coeff given"));
  neighbor->request(this, instance_me);

  // The per-atom history (created once: a second run continues the contacts).
  int ifix = modify->find_fix("DENSA_HISTORY");
  if (ifix < 0) {
    modify->add_fix("DENSA_HISTORY all DENSA/HISTORY");
    ifix = modify->find_fix("DENSA_HISTORY");
  }
  history_ = static_cast<FixDensaHistory*>(modify->fix[ifix]);
  if (mu_ > 0.0) {
    if (!atom->omega_flag || !atom->torque_flag)
      error->all(FLERR, std::string("pair densa friction needs atom_style sphere (omega and torque per atom)"));
    if (!comm->ghost_velocity)
      error->all(FLERR, std::string("pair densa friction needs `comm_modify vel yes`: the tangential spring "
                                    "reads the velocities of ghost atoms"));
  }
  // Each contact's law state, then (friction) its tangential spring and friction work.
  const int sd = laws::with_law(kind_, [](auto law) { return state_doubles<decltype(law)>(); }) +
                 (mu_ > 0.0 ? kTangentialDoubles : 0);
  if (history_->shape(sd, sd > 0 ? max_contacts_ : 0) && comm->me == 0)
    error->warning(FLERR, std::string("pair densa: the restart file's contact history has another shape (the "
                                      "law, friction or max_contacts changed): every contact starts anew"));
  history_->on_post_run = [this] { summary(); };
  // What a restart file keeps of this style beside the rows, and takes back after read_restart.
  // One count for both directions: a field added to one side and not the other would leave a
  // restart's state silently unread.
  constexpr std::size_t kPairStateDoubles = 7;
  history_->pair_state = [this] {
    const std::array<double, kPairStateDoubles> state{
        have_contact_ ? 1.0 : 0.0, tessellated_ ? 1.0 : 0.0, volume_tessellated_, rho_start_,
        prd_last_[0],              prd_last_[1],             prd_last_[2]};
    return std::vector<double>(state.begin(), state.end());
  };
  if (auto& st = history_->restored_pair_state; st.size() == kPairStateDoubles) {
    have_contact_ = st[0] != 0.0;
    tessellated_ = st[1] != 0.0;
    volume_tessellated_ = st[2];
    rho_start_ = st[3];
    for (int a = 0; a < 3; ++a) prd_last_[a] = st[4 + a];
    st.clear();
  }

  // Cut-off 2 R_max; the packing's density (what rho is before the first tessellation).
  double rmax = 0.0, vs = 0.0;
  for (int i = 0; i < atom->nlocal; ++i) {
    rmax = std::max(rmax, atom->radius[i]);
    vs += 4.0 / 3.0 * kPi * std::pow(atom->radius[i], 3);
  }
  double all[2];
  MPI_Allreduce(&rmax, &all[0], 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&vs, &all[1], 1, MPI_DOUBLE, MPI_SUM, world);
  cut_ = 2.0 * all[0];
  // The tessellation of a rank's atoms needs every atom that can share a face with their cells
  // as a ghost: two diameters is ample from rho 0.5 on; each tessellation checks it (the owned
  // cells of all ranks must tile the box).
  if (reads_rho_ && comm->cutghostuser < ghost_diameters_ * cut_) {
    comm->cutghostuser = ghost_diameters_ * cut_;
    if (comm->me == 0)
      error->message(FLERR, fmt::format("pair densa: ghost cut-off raised to {:.6g} ({} diameters) for "
                                        "the Voronoi cells", comm->cutghostuser, ghost_diameters_));
  }
  if (!tessellated_) rho_start_ = all[1] / (domain->xprd * domain->yprd * domain->zprd);
}

// End of a run: the kept states that pairs took again (and any a full row gave away), then,
// for a law reading rho, the tessellations (slowest rank) and the contacts that read its cap.
void PairDensa::summary() {
  long long counts[2] = {returned_, evicted_}, total[2] = {0, 0};
  MPI_Allreduce(counts, total, 2, MPI_LONG_LONG, MPI_SUM, world);
  if (comm->me == 0 && total[0] + total[1] > 0)
    LAMMPS_NS::utils::logmesg(lmp, fmt::format("pair densa: {} contact states taken again by pairs that had left "
                                               "the neighbour list{}\n",
                                               total[0],
                                               total[1] == 0 ? std::string()
                                                             : fmt::format("; {} kept states gave way to new contacts "
                                                                           "in full rows (max_contacts)", total[1])));
  if (!reads_rho_) return;
  double slowest = 0.0;
  long long capped = 0;
  MPI_Allreduce(&tessellation_seconds_, &slowest, 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&capped_, &capped, 1, MPI_LONG_LONG, MPI_SUM, world);
  if (comm->me == 0)
    LAMMPS_NS::utils::logmesg(lmp, fmt::format("pair densa: {} tessellations ({} redone with every ghost), "
                                               "{:.3f} s (slowest rank); {} contact evaluations read rho at "
                                               "its cap\n",
                                               tessellations_, retries_, slowest, capped));
}

double PairDensa::init_one(int i, int j) {
  if (setflag[i][j] == 0) error->all(FLERR, fmt::format("pair densa: pair_coeff {} {} not set", i, j));
  return cut_;
}

// rho_i of the owned atoms from the radical cells: at the first step with a contact, then
// every K steps; forward to the ghosts when it changed or the ghosts were rebuilt. Each rank
// tessellates its owned and ghost atoms (Densa's power_cells, walls at the ghost layer's
// outer bounds): the owned cells are exact when the ghost layer holds all their neighbours,
// which the sum over all ranks checks (it must be the box volume).
void PairDensa::refresh_density() {
  if (!have_contact_) return;
  const bool due = !tessellated_ || update->ntimestep % every_ == 0;
  if (due) {
    const auto t0 = std::chrono::steady_clock::now();
    const double box_volume = domain->xprd * domain->yprd * domain->zprd;
    // The ghosts within the layer the last cells needed (a quarter more, and R_max), or all of
    // them when that was not enough: the sum over the ranks decides, for all of them at once.
    double total = tessellate(layer_);
    if (std::abs(total - box_volume) > 1e-9 * box_volume && std::isfinite(layer_)) {
      ++retries_;
      total = tessellate(std::numeric_limits<double>::infinity());
    }
    if (std::abs(total - box_volume) > 1e-9 * box_volume)
      error->all(FLERR, fmt::format("pair densa: step {}: the owned Voronoi cells sum to {:.12g} of the box "
                                    "volume: a neighbour of a cell is not a ghost; raise "
                                    "pair_style densa ... ghost_diameters (now {})",
                                    update->ntimestep, total / box_volume, ghost_diameters_));
    volume_tessellated_ = box_volume;
    tessellated_ = true;
    ++tessellations_;
    tessellation_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (tessellated_ && (due || neighbor->ago == 0)) {
    comm->forward_comm_fix(history_, 1);
    // The force pass reads rho of both atoms of every pair: from one contiguous array, not
    // from the atoms' history rows (a cache line each).
    const int nall = atom->nlocal + atom->nghost;
    rho_.resize(nall);
    for (int i = 0; i < nall; ++i) rho_[i] = history_->row(i)[0];
  }
}

// Power cells of this rank's owned atoms (Densa's power_cells) with the ghosts they need. An
// axis the rank spans whole (periodic, not split among ranks) is the box's own periodic axis:
// owned atoms only, as Densa's engine tessellates them (one rank: exactly the engine's cells).
// Along a split axis the ghosts at most `layer` outside the subdomain are added and the axis is
// closed periodically just beyond them: the far side's sites then sit a layer away from every
// owned cell, so they cannot cut it when the layer holds all its neighbours, and the cells
// near the seam stay small (with walls there the outer cells would be unbounded, and costly).
// Sets rho of the owned atoms and the layer the next tessellation needs; returns the sum of the
// owned cell volumes over all ranks (the box volume when every cell is exact).
double PairDensa::tessellate(double layer) {
  const int nlocal = atom->nlocal;
  const int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic};
  bool whole[3], split = false;
  for (int a = 0; a < 3; ++a) {
    whole[a] = periodic[a] && domain->sublo[a] == domain->boxlo[a] && domain->subhi[a] == domain->boxhi[a];
    split = split || !whole[a];
  }
  const int nall = split ? nlocal + atom->nghost : nlocal;
  auto outside = [&](const Eigen::Vector3d& x) {  // along the axes this rank does not span
    double d = 0.0;
    for (int a = 0; a < 3; ++a)
      if (!whole[a]) d = std::max({d, domain->sublo[a] - x[a], x[a] - domain->subhi[a]});
    return d;
  };
  centres_.clear();
  radii_.clear();
  sites_.clear();
  seen_.clear();
  voronoi::VoronoiBox box;
  for (int a = 0; a < 3; ++a) {
    box.periodic[a] = periodic[a] != 0;
    box.lo[a] = whole[a] ? domain->boxlo[a] : domain->sublo[a];
    box.hi[a] = whole[a] ? domain->boxhi[a] : domain->subhi[a];
  }
  const double r_max = 0.5 * cut_, same = 1e-9 * r_max;
  for (int i = 0; i < nall; ++i) {
    Eigen::Vector3d c(atom->x[i][0], atom->x[i][1], atom->x[i][2]);
    for (int a = 0; a < 3; ++a)
      if (whole[a]) {  // into the box (owned atoms may be a skin outside between reneighbourings)
        const double L = domain->boxhi[a] - domain->boxlo[a];
        c[a] -= L * std::floor((c[a] - domain->boxlo[a]) / L);
      }
    if (i >= nlocal) {
      if (outside(c) > layer) continue;
      // An image along a whole axis lands on its original: keep one site per atom and place.
      bool dup = false;
      auto [it, fresh] = seen_.try_emplace(atom->tag[i]);
      if (!fresh)
        for (int k : it->second) dup = dup || (centres_[k] - c).cwiseAbs().maxCoeff() < same;
      if (dup) continue;
      it->second.push_back(static_cast<int>(centres_.size()));
    } else {
      seen_[atom->tag[i]].push_back(static_cast<int>(centres_.size()));
    }
    const double r = atom->radius[i];
    for (int a = 0; a < 3; ++a)
      if (!whole[a]) {  // close the axis beyond every site
        box.lo[a] = std::min(box.lo[a], c[a] - r_max);
        box.hi[a] = std::max(box.hi[a], c[a] + r_max);
      }
    centres_.push_back(c);
    radii_.push_back(r);
    sites_.push_back(i);
  }
  voronoi::VoronoiResult cells;
  try {
    // Derivatives (the faces) only where the ghost layer is measured from them.
    cells = voronoi::power_cells(centres_, radii_, box,
                                 {.derivatives = split, .margin_hint = 1.1 * margin_});
  } catch (const voronoi::EmptyCellError& e) {
    const int i = sites_[e.particle];
    error->one(FLERR, fmt::format("pair densa: step {}: atom {}{} has an empty Voronoi cell: {}",
                                  update->ntimestep, atom->tag[i], i < nlocal ? "" : " (ghost)", e.what()));
  } catch (const std::exception& e) {
    error->one(FLERR, fmt::format("pair densa: step {}: tessellation failed: {}", update->ntimestep, e.what()));
  }
  margin_ = cells.needed_margin;
  double mine = 0.0, needed = 0.0;
  for (int i = 0; i < nlocal; ++i) {  // owned atoms come first, in order
    mine += cells.volume[i];
    history_->row(i)[0] = 4.0 / 3.0 * kPi * std::pow(atom->radius[i], 3) / cells.volume[i];
    if (split)
      for (int k = cells.face_start[i]; k < cells.face_start[i + 1]; ++k)
        needed = std::max(needed, outside(centres_[cells.faces[k].other]));
  }
  // The sites move much less than R_max between tessellations (K steps at a strain of ~1e-5).
  layer_ = split ? 1.25 * needed + r_max : std::numeric_limits<double>::infinity();
  double total = 0.0;
  MPI_Allreduce(&mine, &total, 1, MPI_DOUBLE, MPI_SUM, world);
  return total;
}

void PairDensa::compute(int eflag, int vflag) {
  ev_init(eflag, vflag);
  laws::visit_law<double>(*model_, [&](auto law, const auto& params) {
    if (mu_ > 0.0)
      compute_law<decltype(law), true>(params);
    else
      compute_law<decltype(law), false>(params);
  });
  for (int a = 0; a < 3; ++a) prd_last_[a] = domain->prd[a];
}

template <class L, bool Friction>
void PairDensa::compute_law(const typename L::template Params<double>& params) {
  using State = typename L::template State<double>;
  using Spring = laws::TangentialState<double>;
  constexpr int sd = state_doubles<L>();             // the law's state in a contact's entry
  constexpr int td = Friction ? kTangentialDoubles : 0;  // then its spring
  if constexpr (L::reads_rho) refresh_density();
  double** x = atom->x;
  double** f = atom->f;
  double** v = atom->v;
  double** omega = atom->omega;
  double** torque = atom->torque;
  const double* radius = atom->radius;
  const LAMMPS_NS::tagint* tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int entry = history_->entry(), slots = history_->slots();
  const double ratio = tessellated_ ? volume_tessellated_ / (domain->xprd * domain->yprd * domain->zprd) : 1.0;
  constexpr int H = FixDensaHistory::kHeader;
  // The set-up pass of a `run` (nothing has moved since the last pass) adds no increment to
  // the springs, as LAMMPS's granular styles skip their history update there.
  const double dt = update->setupflag ? 0.0 : update->dt;
  // The box's affine change since the last pass, 1/lambda - 1 an edge (fix deform remaps the
  // positions, not the velocities): the engine's remap term of a spring's increment.
  double remap[3] = {0.0, 0.0, 0.0};
  if constexpr (Friction)
    for (int a = 0; a < 3; ++a)
      if (prd_last_[a] > 0.0 && !update->setupflag) remap[a] = prd_last_[a] / domain->prd[a] - 1.0;

  // Contact states are updated in place in their atoms' rows and a new contact starts from
  // zero. A pair that leaves the neighbour list keeps its law state, as in Densa's engine (a
  // plastic flat outlives the separation, docs/physics.md): its entry stays, its partner's tag
  // negated, until the pair comes back (`find` matches either sign) or a full row needs the
  // slot. The rows drop the other entries this step did not see (touched_ marks the others):
  // a law without a state keeps nothing of a pair that left (its spring went when it opened).
  if constexpr (sd + td > 0) touched_.assign(static_cast<std::size_t>(nlocal) * slots, 0);
  auto find = [&](int owner, LAMMPS_NS::tagint partner) {
    const double* r = history_->row(owner);
    const int n = static_cast<int>(r[1]);
    const double t = static_cast<double>(partner);
    for (int k = 0; k < n; ++k)
      if (r[H + k * entry] == t || r[H + k * entry] == -t) return k;
    return -1;
  };
  auto store = [&](int owner, int k, LAMMPS_NS::tagint partner, const State& st, const Spring& sp) -> int {
    double* r = history_->row(owner);
    if (k < 0) {  // a new contact
      k = static_cast<int>(r[1]);
      if (k >= slots) {  // the row is full: the first kept state of a pair that left gives way
        k = -1;
        for (int q = 0; q < slots && k < 0; ++q)
          if (r[H + q * entry] < 0.0) k = q;
        if (k < 0)
          error->one(FLERR, fmt::format("pair densa: atom {} has more than max_contacts = {} contacts "
                                        "(pair_style densa ... max_contacts N)", tag[owner], slots));
        ++evicted_;  // the run's summary says how many
      } else {
        r[1] = k + 1;
      }
    } else if (r[H + k * entry] < 0.0) {
      ++returned_;  // a pair that came back to its kept state
    }
    r[H + k * entry] = static_cast<double>(partner);  // live (again)
    if constexpr (sd > 0) std::memcpy(static_cast<void*>(r + H + k * entry + 1), static_cast<const void*>(&st), sizeof(State));
    if constexpr (td > 0) std::memcpy(static_cast<void*>(r + H + k * entry + 1 + sd), static_cast<const void*>(&sp), sizeof(Spring));
    touched_[static_cast<std::size_t>(owner) * slots + k] = 1;
    return k;
  };
  // The slots of each pair: searched by partner tag on a rebuild's pass and the one after it
  // (which records them), read from the record after that.
  const bool rebuilt = neighbor->ago == 0 || update->setupflag;
  const bool use_slots = sd + td > 0 && slots_valid_ && !rebuilt;
  const bool make_slots = sd + td > 0 && !slots_valid_ && !rebuilt;
  if (rebuilt) slots_valid_ = false;
  if (make_slots) {
    std::size_t pairs = 0;
    for (int ii = 0; ii < list->inum; ++ii) pairs += static_cast<std::size_t>(list->numneigh[list->ilist[ii]]);
    slot_i_.assign(pairs, -1);
    slot_j_.assign(pairs, -1);
  }
  std::size_t pos = 0;  // the pair's place in the list

  bool contact = false;
  long long capped = 0;
  const int inum = list->inum;
  for (int ii = 0; ii < inum; ++ii) {
    const int i = list->ilist[ii];
    const int* jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    for (int jj = 0; jj < jnum; ++jj, ++pos) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const auto g = laws::pair_geometry(radius[i], radius[j], r);
      State s{};
      Spring spring{};
      int k = -1;
      if constexpr (sd + td > 0) {
        k = use_slots ? slot_i_[pos] : find(i, tag[j]);
        if (k >= 0) {
          const double* e = history_->row(i) + H + k * entry + 1;
          if constexpr (sd > 0) std::memcpy(static_cast<void*>(&s), static_cast<const void*>(e), sizeof(State));
          if constexpr (td > 0) std::memcpy(static_cast<void*>(&spring), static_cast<const void*>(e + sd), sizeof(Spring));
        }
      }
      if (k < 0 && !(g.delta > 0.0)) continue;  // apart and never touched: no force, no state
      double rho = 0.0;
      if constexpr (L::reads_rho)
        rho = tessellated_ ? 0.5 * (rho_[i] * ratio + rho_[j] * ratio) : rho_start_;
      const auto o = L::evaluate(g, rho, params, s);
      capped += o.rho_capped;
      if (o.critical_stiffness > 0.0) contact = true;
      const double fn = o.force;
      // The tangential spring, from the pair's atom of lower tag (a) towards the other (b), so
      // that both ranks of a contact across them compute it alike; F_t is the force on a.
      Eigen::Vector3d ft = Eigen::Vector3d::Zero(), nxf = Eigen::Vector3d::Zero();
      double lever_i = 0.0, lever_j = 0.0;
      if constexpr (Friction) {
        if (!(fn > 0.0 && g.delta > 0.0)) {
          spring = {};  // an open contact loses its spring (as in the engine)
        } else {
          using V = Eigen::Map<const Eigen::Vector3d>;
          const bool i_first = tag[i] < tag[j];
          const int pa = i_first ? i : j, pb = i_first ? j : i;
          const double sgn = i_first ? -1.0 : 1.0;  // x_b - x_a from x_i - x_j
          const Eigen::Vector3d n(sgn * dx / r, sgn * dy / r, sgn * dz / r);
          const double lever_a = radius[pa] - 0.5 * g.delta, lever_b = r - lever_a;
          const Eigen::Vector3d wl = lever_a * V(omega[pa]) + lever_b * V(omega[pb]);
          const Eigen::Vector3d du =
              (V(v[pa]) - V(v[pb]) + wl.cross(n)) * dt + (Eigen::Vector3d(remap[0], remap[1], remap[2]) * r).cwiseProduct(n);
          const double a = L::contact_radius(g, params, s);
          const auto t = laws::tangential<double>({n[0], n[1], n[2]}, {du[0], du[1], du[2]}, fn, a, {mu_, g_star_}, spring);
          const Eigen::Vector3d fa(t.force[0], t.force[1], t.force[2]);  // on a
          ft = i_first ? fa : Eigen::Vector3d(-fa);                      // on i
          nxf = n.cross(fa);  // the torque on each is its lever times n x F_t (F_t on a)
          lever_i = i_first ? lever_a : lever_b;
          lever_j = i_first ? lever_b : lever_a;
        }
      }
      if constexpr (sd + td > 0) {
        const int ki = store(i, k, tag[j], s, spring);
        const int kj = j < nlocal ? store(j, use_slots ? slot_j_[pos] : find(j, tag[i]), tag[i], s, spring) : -1;
        if (use_slots || make_slots) {
          slot_i_[pos] = ki;
          slot_j_[pos] = kj;
        }
      }
      if (!(fn > 0.0)) continue;
      if (!std::isfinite(fn) || g.delta > 1.5 * std::min(radius[i], radius[j]))
        error->one(FLERR, fmt::format("pair densa: step {}: contact {}-{} has overlap delta/R = {:.3f} and force "
                                      "{:.3g} N: the run is unstable; lower the timestep or the strain rate",
                                      update->ntimestep, tag[i], tag[j], g.delta / std::min(radius[i], radius[j]), fn));
      const double fpair = fn / r;  // along x_i - x_j: repulsive
      f[i][0] += dx * fpair;
      f[i][1] += dy * fpair;
      f[i][2] += dz * fpair;
      if (j < nlocal) {
        f[j][0] -= dx * fpair;
        f[j][1] -= dy * fpair;
        f[j][2] -= dz * fpair;
      }
      if (evflag) ev_tally(i, j, nlocal, 0, 0.0, 0.0, fpair, dx, dy, dz);
      if constexpr (Friction) {
        for (int c = 0; c < 3; ++c) {
          f[i][c] += ft[c];
          torque[i][c] += lever_i * nxf[c];
        }
        if (j < nlocal)
          for (int c = 0; c < 3; ++c) {
            f[j][c] -= ft[c];
            torque[j][c] += lever_j * nxf[c];
          }
        if (evflag) ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, ft[0], ft[1], ft[2], dx, dy, dz);
      }
    }
  }
  if (make_slots) slots_valid_ = true;
  if constexpr (sd + td > 0)
    for (int i = 0; i < nlocal; ++i) {  // keep the contacts seen this step and the states kept, in order
      double* r = history_->row(i);
      const int n = static_cast<int>(r[1]);
      const std::uint8_t* t = touched_.data() + static_cast<std::size_t>(i) * slots;
      int kept = 0;
      for (int k = 0; k < n; ++k) {
        double* e = r + H + k * entry;
        bool keep = t[k] != 0;
        if constexpr (sd > 0)
          if (!keep && std::any_of(e + 1, e + 1 + sd, [](double q) { return q != 0.0; })) {
            keep = true;  // a pair that left the list with a state: kept for its return
            e[0] = -std::abs(e[0]);
            std::fill(e + 1 + sd, e + 1 + sd + td, 0.0);  // its spring went when it opened
          }
        if (keep) {
          if (kept != k) std::memmove(r + H + kept * entry, e, sizeof(double) * entry);
          ++kept;
        }
      }
      r[1] = kept;
    }

  // Densa's engine tessellates from the step after the first contact anywhere.
  if (!have_contact_) {
    int mine = contact ? 1 : 0, any = 0;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
    have_contact_ = any != 0;
  }
  if (capped > 0 && capped_ == 0)
    error->warning(FLERR, fmt::format("pair densa: step {}: contacts read rho at the law's cap (rho_cap)", update->ntimestep));
  capped_ += capped;
}

}  // namespace densa::apps::lammps
