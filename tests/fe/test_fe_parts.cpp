// The parts of the FE generator on their own: the program runner (argv, no shell), the mesh
// file densa-mesh and densa exchange, the .dat parser's errors and the increments, the cache
// key, and the solver run with its cache against a stand-in solver (a shell script written
// here), so that none of it needs CalculiX.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>
#include <numbers>

#include "dem/common/error.hpp"
#include "unitcell/fe/calculix_deck.hpp"
#include "unitcell/fe/ccx_run.hpp"
#include "unitcell/fe/fe_reference.hpp"
#include "unitcell/fe/process.hpp"

using namespace densa;
namespace fs = std::filesystem;

namespace {

Material lead() { return {"lead", 20.5e6, 4.17, 16e9, 0.44, 11340, "test"}; }

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool has_part_file(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".part") return true;
  return false;
}

fs::path write_script(const fs::path& dir, const std::string& name, const std::string& body) {
  const fs::path p = dir / name;
  std::ofstream(p) << "#!/bin/sh\n" << body;
  fs::permissions(p, fs::perms::owner_all, fs::perm_options::add);
  return p;
}

// Two tetrahedra sharing a face; every number and index chosen by hand.
unitcell::fe::OctantMesh two_tets() {
  unitcell::fe::OctantMesh m;
  m.radius = 0.15;
  m.mesh_size = 0.1 / 3;  // not short in decimal: the file must keep every bit
  for (int i = 0; i < 11; ++i) m.nodes.emplace_back(0.1 * i, std::sqrt(2.0) * i, 1.0 / (i + 3));
  m.tets = {{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {1, 2, 3, 10, 4, 5, 6, 7, 8, 9}};
  m.sphere_faces = {{0, 3}, {1, 4}};
  m.symmetry_nodes = {std::vector<int>{0, 1}, std::vector<int>{2}, std::vector<int>{}};
  return m;
}

// Edge lengths of the tets' straight corner edges, split by where the tet is: `near` the tets
// with a corner within `near_r` of a contact point (R,0,0), (0,R,0), (0,0,R); `far` the tets
// whose corners are all farther than `far_r` from every contact point.
struct EdgeStats {
  double near_max = 0.0, near_mean = 0.0, far_mean = 0.0;
  int near_tets = 0, far_tets = 0;
};

EdgeStats edge_stats(const unitcell::fe::OctantMesh& m, double near_r, double far_r) {
  const double R = m.radius;
  const Eigen::Vector3d contact[3] = {{R, 0, 0}, {0, R, 0}, {0, 0, R}};
  EdgeStats s;
  double near_sum = 0.0, far_sum = 0.0;
  for (const auto& t : m.tets) {
    double dmin = 1e300, dmax_of_min = 0.0;  // nearest corner to a contact; farthest-from-all
    for (int k = 0; k < 4; ++k) {
      double dk = 1e300;
      for (const auto& c : contact) dk = std::min(dk, (m.nodes[t[k]] - c).norm());
      dmin = std::min(dmin, dk);
      dmax_of_min = k == 0 ? dk : std::min(dmax_of_min, dk);
    }
    double longest = 0.0, sum = 0.0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        const double l = (m.nodes[t[a]] - m.nodes[t[b]]).norm();
        longest = std::max(longest, l);
        sum += l / 6;
      }
    if (dmin < near_r) {
      s.near_max = std::max(s.near_max, longest);
      near_sum += sum;
      ++s.near_tets;
    }
    if (dmax_of_min > far_r) {
      far_sum += sum;
      ++s.far_tets;
    }
  }
  s.near_mean = s.near_tets ? near_sum / s.near_tets : 0.0;
  s.far_mean = s.far_tets ? far_sum / s.far_tets : 0.0;
  return s;
}

}  // namespace

TEST_CASE("Programs run from an argv vector: nothing passes through a shell", "[fe]") {
  const auto r = unitcell::fe::run_process({"printf", "%s|", "a b", "it's", "$HOME", "*", "x;y"});
  REQUIRE(r.spawn_error == 0);
  CHECK(r.exit_code == 0);
  CHECK(r.output == "a b|it's|$HOME|*|x;y|");
  const fs::path d = fresh_dir("densa_test_process");
  std::vector<std::string> lines;
  const auto q = unitcell::fe::run_process({"sh", "-c", "pwd; echo \"$DENSA_TEST_VAR\" >&2; exit 7"}, d.string(),
                                 {{"DENSA_TEST_VAR", "v w"}},
                                 [&](std::string_view l) { lines.emplace_back(l); });
  CHECK(q.exit_code == 7);
  REQUIRE(lines.size() == 2);
  CHECK(fs::equivalent(lines[0], d));
  CHECK(lines[1] == "v w");
  CHECK(unitcell::fe::run_process({"densa-no-such-program-here"}).spawn_error == ENOENT);
}

TEST_CASE("The mesh file reads back bit-identical and names the line of an error", "[fe]") {
  const auto m = two_tets();
  const auto text = unitcell::fe::format_mesh_text(m);
  const auto b = unitcell::fe::parse_mesh_text(text, "t.mesh");
  CHECK(b.radius == m.radius);
  CHECK(b.mesh_size == m.mesh_size);
  REQUIRE(b.nodes.size() == m.nodes.size());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) CHECK(b.nodes[i] == m.nodes[i]);
  CHECK(b.tets == m.tets);
  CHECK(b.sphere_faces == m.sphere_faces);
  CHECK(b.symmetry_nodes == m.symmetry_nodes);
  // Line 1 magic, 2 radius, 3 "nodes 11", 4-14 nodes, 15 "tets 2", 16-17 tets, 18 "faces 2".
  std::string bad = text;
  bad.replace(bad.find("1 2 3 10 4"), 10, "1 2 3 11 4");  // node 11 of 11
  CHECK_THROWS_WITH(unitcell::fe::parse_mesh_text(bad, "t.mesh"),
                    Catch::Contains("t.mesh, line 17") && Catch::Contains("node index 11 is outside [0, 11)"));
  CHECK_THROWS_WITH(unitcell::fe::parse_mesh_text(text.substr(0, text.find("faces")), "t.mesh"),
                    Catch::Contains("t.mesh, line 18") && Catch::Contains("faces <count>"));
  CHECK_THROWS_WITH(unitcell::fe::parse_mesh_text("a gmsh file\n", "t.mesh"),
                    Catch::Contains("t.mesh, line 1") && Catch::Contains("densa-mesh"));
  bad = text;
  bad.replace(bad.find("0 3\n"), 4, "0 5\n");
  CHECK_THROWS_WITH(unitcell::fe::parse_mesh_text(bad, "t.mesh"), Catch::Contains("line 19") && Catch::Contains("face 5"));
  const fs::path d = fresh_dir("densa_test_mesh_file");
  unitcell::fe::write_mesh_file((d / "m.mesh").string(), m);
  CHECK(slurp(d / "m.mesh") == text);
  CHECK_FALSE(has_part_file(d));
  CHECK_THROWS_WITH(unitcell::fe::read_mesh_file((d / "none.mesh").string()), Catch::Contains("none.mesh"));
}

TEST_CASE("densa-mesh meshes the octant and densa reads it back", "[fe]") {
  const fs::path d = fresh_dir("densa_test_mesher");
  const double R = 0.15;
  const auto m = unitcell::fe::mesh_octant_program(DENSA_MESH_BIN, R, R / 3, (d / "octant.mesh").string());
  CHECK(m.radius == R);
  CHECK(m.mesh_size == R / 3);
  // Straight-sided tets inside the curved octant: a little less than pi R^3 / 6.
  const double octant = std::numbers::pi * R * R * R / 6;
  CHECK(m.volume() < octant);
  CHECK(m.volume() > 0.9 * octant);
  for (int a = 0; a < 3; ++a) {
    REQUIRE_FALSE(m.symmetry_nodes[a].empty());
    for (const int i : m.symmetry_nodes[a]) CHECK(std::abs(m.nodes[i][a]) < 1e-12);
  }
  CHECK_FALSE(m.sphere_faces.empty());
  CHECK_FALSE(has_part_file(d));
  CHECK_THROWS_WITH(unitcell::fe::mesh_octant_program((d / "no-mesher").string(), R, R / 3, (d / "x").string()),
                    Catch::Contains("no-mesher") && Catch::Contains("next to densa"));
  // The mesher's own error reaches the caller: a folder that does not exist.
  CHECK_THROWS_WITH(unitcell::fe::mesh_octant_program(DENSA_MESH_BIN, R, R / 3, (d / "none" / "m").string()),
                    Catch::Contains("exit 2") && Catch::Contains("does not exist"));
}

TEST_CASE("The .dat parser names the line, and increments come from the three back faces", "[fe]") {
  CHECK_THROWS_WITH(unitcell::fe::parse_ccx_dat("\n total force (fx,fy,fz) for set BX and time  0.1E+00\n\n x\n", "c.dat"),
                    Catch::Contains("c.dat, line 4") && Catch::Contains("(line 2)"));
  CHECK_THROWS_WITH(unitcell::fe::parse_ccx_dat(" total force (fx,fy,fz) for set BX and time  0.1Q\n 1 2 3\n", "c.dat"),
                    Catch::Contains("c.dat, line 1") && Catch::Contains("'0.1Q'"));
  unitcell::fe::FeOptions o;
  o.material = lead();
  o.rho_max = 0.8;
  const std::string dat =
      " total force (fx,fy,fz) for set BX and time  0.1000000E+01\n\n  -1.0E-01 7 7\n"
      " total force (fx,fy,fz) for set BY and time  0.1000000E+01\n\n  7 -2.0E-01 7\n"
      " total force (fx,fy,fz) for set BZ and time  0.1000000E+01\n\n  7 7 -3.0E-01\n";
  const auto inc = unitcell::fe::fe_increments(unitcell::fe::parse_ccx_dat(dat), o);
  REQUIRE(inc.size() == 1);
  // At t = 1 the cell is the cube of volume V / rho_max; forces x 4, compression positive.
  const double R = 0.15, L = std::cbrt(4.0 / 3.0 * std::numbers::pi * R * R * R / 0.8);
  CHECK(inc[0].rho == Approx(0.8).epsilon(1e-12));
  CHECK(inc[0].fx == Approx(0.4));
  CHECK(inc[0].fy == Approx(0.8));
  CHECK(inc[0].fz == Approx(1.2));
  CHECK(inc[0].szz == Approx(1.2 / (L * L) * 1e6).epsilon(1e-12));
  CHECK(inc[0].sxx == Approx(0.4 / (L * L) * 1e6).epsilon(1e-12));
  CHECK_THROWS_WITH(unitcell::fe::fe_increments({{1.0, "SYMX", {0, 0, 0}}}, o, "c.dat"),
                    Catch::Contains("c.dat") && Catch::Contains("'SYMX'"));
}

TEST_CASE("The cache key holds every input that changes the result", "[fe]") {
  unitcell::fe::FeOptions a;
  a.material = lead();
  a.rho_max = 0.9;
  unitcell::fe::FeOptions b = a;
  b.rho_max = 0.9 + 1e-12;  // a different deck (its heading prints rho_max shortest-exact)
  CHECK(a.cache_key("CalculiX Version 2.20") != b.cache_key("CalculiX Version 2.20"));
  CHECK(a.cache_key("CalculiX Version 2.20") != a.cache_key("CalculiX Version 2.21"));
  b = a;
  b.threads = 1;
  b.work_dir = "elsewhere";
  b.material.name = "renamed";
  CHECK(a.cache_key("v") == b.cache_key("v"));
  for (auto change : {+[](unitcell::fe::FeOptions& o) { o.material.poisson = 0.3; },
                      +[](unitcell::fe::FeOptions& o) { o.path = PathKind::die; },
                      +[](unitcell::fe::FeOptions& o) { o.mesh_fraction = 0.25; },
                      +[](unitcell::fe::FeOptions& o) { o.min_increment = 1e-6; },
                      +[](unitcell::fe::FeOptions& o) { o.hardening_points = 41; }}) {
    b = a;
    change(b);
    CHECK(a.cache_key("v") != b.cache_key("v"));
  }
}

TEST_CASE("The solver run writes atomically and its cache reuses only the same inputs", "[fe]") {
  const fs::path d = fresh_dir("densa_test_ccx_run");
  // Stands in for ccx: -v prints a version, -i JOB checks the deck and writes a .dat block.
  const auto fake = write_script(d, "fake-ccx",
                                 "[ \"$1\" = -v ] && { echo ' This is Version 9.9'; exit 201; }\n"
                                 "grep -q '^\\*HEADING' \"$2.inp\" || exit 9\n"
                                 "echo \"threads $OMP_NUM_THREADS $CCX_NPROC_EQUATION_SOLVER\"\n"
                                 "printf ' total force (fx,fy,fz) for set BZ and time 1.0\\n 0 0 -1\\n'"
                                 " > \"$2.dat\"\n");
  CHECK(unitcell::fe::ccx_version(fake.string()) == "CalculiX Version 9.9");
  CHECK_THROWS_WITH(unitcell::fe::ccx_version((d / "no-ccx").string()),
                    Catch::Contains("no-ccx") && Catch::Contains("not found"));

  unitcell::fe::CcxJob job;
  job.ccx = fake.string();
  job.threads = 3;
  job.dir = (d / "run").string();
  job.inputs = "inputs A";
  CHECK_FALSE(unitcell::fe::find_finished_run(job).has_value());
  const std::string deck = "*HEADING\nnot a real deck\n";
  const auto r = unitcell::fe::run_ccx(job, deck, 12, 34, std::chrono::steady_clock::now(), false);
  CHECK_FALSE(r.from_cache);
  CHECK(r.exit_code == 0);
  CHECK(r.log == "threads 3 3\n");
  CHECK(slurp(d / "run" / "cell.inp") == deck);
  CHECK(slurp(d / "run" / "cell.log") == r.log);
  CHECK(fs::exists(d / "run" / "cell.dat"));
  CHECK_FALSE(has_part_file(d));

  const auto hit = unitcell::fe::find_finished_run(job);
  REQUIRE(hit.has_value());
  CHECK(hit->from_cache);
  CHECK(hit->nodes == 12);
  CHECK(hit->elements == 34);
  CHECK(hit->log == r.log);
  CHECK(hit->wall_seconds == r.wall_seconds);
  unitcell::fe::CcxJob other = job;
  other.inputs = "inputs B";  // same folder, other inputs: not reused
  CHECK_FALSE(unitcell::fe::find_finished_run(other).has_value());
  fs::remove(d / "run" / "cell.dat");  // a marker without its results: not reused either
  CHECK_FALSE(unitcell::fe::find_finished_run(job).has_value());

  // A solver ended by a signal leaves no marker: the next call solves again.
  const auto killed = write_script(d, "killed-ccx", "echo started\nkill -9 $$\n");
  job.ccx = killed.string();
  CHECK_THROWS_WITH(unitcell::fe::run_ccx(job, deck, 1, 1, std::chrono::steady_clock::now(), false),
                    Catch::Contains("signal 9"));
  CHECK_FALSE(fs::exists(d / "run" / "finished"));
  CHECK(slurp(d / "run" / "cell.log") == "started\n");
  CHECK_FALSE(has_part_file(d));
}

TEST_CASE("A contact-refined mesh is fine at the contact points and coarse away from them", "[fe]") {
  const fs::path d = fresh_dir("densa_test_mesher_graded");
  const double R = 0.15, h = R / 6, hc = R / 30, grading = 0.5 * R;
  // Graded from the points themselves (zone 0): the cheapest graded mesh.
  const auto g = unitcell::fe::mesh_octant_program(DENSA_MESH_BIN, R, h, (d / "g.mesh").string(), hc,
                                                   0.0, grading);
  CHECK(g.contact_size == hc);
  CHECK(g.zone == 0.0);
  CHECK(g.grading == grading);
  const double octant = std::numbers::pi * R * R * R / 6;
  CHECK(g.volume() < octant);
  CHECK(g.volume() > 0.97 * octant);
  const auto u = unitcell::fe::mesh_octant_program(DENSA_MESH_BIN, R, h, (d / "u.mesh").string());
  CHECK(u.contact_size == 0.0);
  // Gmsh's mean edge is up to about 1.25 x the size it is asked for (measured, tets by centroid:
  // 1.23 h for uniform R/6, 1.28 h for R/10), so the bounds allow that. Near: tets
  // whose centroid is within 0.05 R of a contact point, where the requested size is at most
  // hc + (h - hc) 0.05 / 0.5 = 1.4 hc. Measured: mean 1.24 hc, longest edge 2.4 hc; the uniform
  // R/6 mesh has 0.17-0.22 R (5-6.6 hc) there, so these bounds fail on it (checked below).
  const auto s = edge_stats(g, 0.05 * R, 0.75 * R);
  const auto su = edge_stats(u, 0.05 * R, 0.75 * R);
  REQUIRE(s.near_tets > 0);
  REQUIRE(s.far_tets > 0);
  INFO("graded: near max " << s.near_max / R << " R, near mean " << s.near_mean / R
                           << " R, far mean " << s.far_mean / R << " R");
  INFO("uniform: near max " << su.near_max / R << " R, near mean " << su.near_mean / R
                            << " R, far mean " << su.far_mean / R << " R");
  CHECK(s.near_mean <= 1.4 * hc);
  CHECK(s.near_max <= 3.0 * hc);
  CHECK(su.near_mean > 3.0 * hc);
  // Beyond the grading distance (every corner 0.75 R from every contact point) the size is
  // back to h: measured mean 1.03 h graded, 1.12 h uniform.
  CHECK(s.far_mean == Approx(h).epsilon(0.25));
  CHECK(s.far_mean == Approx(su.far_mean).epsilon(0.15));
  CHECK(g.tets.size() > u.tets.size() * 3 / 2);
  // With a zone of 0.2 R the size is hc out to 0.2 R (centroids within 0.15 R measured).
  const auto z = unitcell::fe::mesh_octant_program(DENSA_MESH_BIN, R, h, (d / "z.mesh").string(), hc,
                                                   0.2 * R, grading);
  const auto sz = edge_stats(z, 0.15 * R, 0.75 * R);
  INFO("zone 0.2 R: near max " << sz.near_max / R << " R, near mean " << sz.near_mean / R << " R");
  CHECK(sz.near_mean <= 1.4 * hc);
  CHECK(sz.near_max <= 3.0 * hc);
  // The graded mesh file says how it was made; the uniform one is as before.
  CHECK(slurp(d / "z.mesh").find(fmt::format("contact {} zone {} grading {}", hc, 0.2 * R, grading)) !=
        std::string::npos);
  CHECK(slurp(d / "u.mesh").find("contact") == std::string::npos);
  CHECK(unitcell::fe::read_mesh_file((d / "z.mesh").string()).zone == 0.2 * R);
  // densa-mesh's own checks of the options.
  const auto mesher = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {DENSA_MESH_BIN, "--radius", "0.15", "--size", "0.025", "--out",
                               (d / "x.mesh").string()});
    return unitcell::fe::run_process(args);
  };
  auto r = mesher({"--contact-size", "0.005"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--contact-size and --grading go together"));
  r = mesher({"--contact-size", "0.025", "--grading", "0.05"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--contact-size must be smaller than --size"));
  r = mesher({"--contact-size", "0.005", "--zone", "-0.01", "--grading", "0.05"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--zone '-0.01' must be a number >= 0"));
  r = mesher({"--zone", "0.01"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--zone needs --contact-size"));
}

TEST_CASE("The contact-refined mesh option is validated, keyed and recorded", "[fe]") {
  unitcell::fe::FeOptions o;
  o.material = lead();
  o.mesh_fraction = 1.0 / 6;
  // No option: the key text is exactly the one before the option existed (cached runs stay).
  CHECK(o.cache_inputs("V") ==
        "sigma0=20500000 m=4.17 E=16000000000 nu=0.44 path=iso rho_max=0.97 R=0.15 "
        "mesh=0.16666666666666666 penalty=10 block=1000 increments=0.002,1e-07,0.01 "
        "hardening=40,5 solver=V v4");
  unitcell::fe::FeOptions g = o;
  g.contact_mesh_fraction = 1.0 / 30;
  CHECK_NOTHROW(g.validate());
  CHECK(g.cache_inputs("V").find("mesh=0.16666666666666666 contact_mesh=0.03333333333333333 "
                                 "zone=0 grading=0.5 ") != std::string::npos);
  CHECK(g.cache_key("V") != o.cache_key("V"));
  for (auto change : {+[](unitcell::fe::FeOptions& x) { x.contact_grading = 0.4; },
                      +[](unitcell::fe::FeOptions& x) { x.contact_zone = 0.3; },
                      +[](unitcell::fe::FeOptions& x) { x.contact_mesh_fraction = 1.0 / 15; }}) {
    unitcell::fe::FeOptions x = g;
    change(x);
    CHECK(x.cache_key("V") != g.cache_key("V"));
  }
  unitcell::fe::FeOptions g2 = o;
  g2.contact_grading = 0.4;  // without refinement zone and grading change nothing
  g2.contact_zone = 0.3;
  CHECK(g2.cache_key("V") == o.cache_key("V"));

  g2 = g;
  g2.contact_mesh_fraction = 1.0 / 6;  // not finer than --mesh-size
  CHECK_THROWS_WITH(g2.validate(), Catch::Contains("--contact-mesh-size = 0.1666") &&
                                       Catch::Contains("(0.01 R, --mesh-size = 0.1666"));
  g2.contact_mesh_fraction = 0.005;
  CHECK_THROWS_WITH(g2.validate(), Catch::Contains("--contact-mesh-size = 0.005 R is outside"));
  g2.contact_mesh_fraction = -0.1;
  CHECK_THROWS_AS(g2.validate(), InputError);
  g2 = g;
  g2.contact_grading = 2.0;
  CHECK_THROWS_WITH(g2.validate(), Catch::Contains("--contact-grading = 2 R is outside [0.05, 1.5]"));
  g2 = g;
  g2.contact_zone = 0.6;
  CHECK_THROWS_WITH(g2.validate(), Catch::Contains("--contact-zone = 0.6 R is outside [0, 0.5]"));

  // The penalty slope is per element at the contact: 10 E / (R/30) when graded.
  const auto slope = [](const std::string& deck) {
    const std::string key = "PRESSURE-OVERCLOSURE=LINEAR\n";
    const auto p = deck.find(key) + key.size();
    return std::stod(deck.substr(p, deck.find('\n', p) - p));
  };
  const auto m = two_tets();
  CHECK(slope(unitcell::fe::calculix_deck(m, o)) == Approx(10 * 16e3 / (0.15 / 6)).epsilon(1e-9));
  CHECK(slope(unitcell::fe::calculix_deck(m, g)) == Approx(10 * 16e3 / (0.15 / 30)).epsilon(1e-9));

  // The curve says how it was meshed.
  unitcell::fe::FeResult r;
  r.increments = {{0.5, 0.55, 1e6, 1e6, 1e6, 0.1, 0.1, 0.1}, {1.0, 0.6, 2e6, 2e6, 2e6, 0.2, 0.2, 0.2}};
  r.nodes = 10;
  r.elements = 2;
  const auto cu = unitcell::fe::fe_curve(r, o, {});
  CHECK(*cu.find_meta("mesh") == "Gmsh, C3D10 second-order tetrahedra, size 0.16666666666666666 R; "
                                 "sphere: 10 nodes, 2 elements");
  CHECK(cu.find_meta("contact")->find("10 E / element size") != std::string::npos);
  g.contact_zone = 0.3;
  const auto cg = unitcell::fe::fe_curve(r, g, {});
  CHECK(cg.find_meta("mesh")->find("size 0.16666666666666666 R, 0.03333333333333333 R within 0.3 R "
                                   "of the three contact points, growing linearly to the size over "
                                   "0.5 R further") != std::string::npos);
  CHECK(cg.find_meta("contact")->find("10 E / contact element size") != std::string::npos);
}
