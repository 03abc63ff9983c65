// The parts of the FE generator on their own: the program runner (argv, no shell), the mesh
// file densa-mesh and densa exchange, the .dat parser's errors and the increments, the cache
// key, and the solver run with its cache against a stand-in solver (a shell script written
// here), so that none of it needs CalculiX.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "dem/common/error.hpp"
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
