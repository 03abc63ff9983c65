// The densa CLI end to end: a good run writes a complete file; bad input gives a clear message
// naming the option or file and the allowed values, a non-zero exit, and no output file.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "dem/io/curve_file.hpp"
#include "dem/laws/registry.hpp"

namespace fs = std::filesystem;

namespace {
struct Result {
  int status;
  std::string output;
};

// Runs a program with its arguments (both streams captured).
Result run_program(const std::string& program, const std::string& args) {
  const std::string cmd = program + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int rc = pclose(p);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, out};
}

Result run_densa(const std::string& args) { return run_program(DENSA_BIN, args); }

fs::path scratch() {
  const auto d = fs::temp_directory_path() / "densa_test_cli";
  fs::create_directories(d);
  return d;
}

void expect_error(const std::string& args, const std::string& message) {
  const auto out = scratch() / "bad.csv";
  fs::remove(out);
  const auto r = run_densa(args + " --out " + out.string());
  INFO(args << "\n" << r.output);
  CHECK(r.status != 0);
  CHECK_THAT(r.output, Catch::Contains(message));
  CHECK_FALSE(fs::exists(out));
}
}  // namespace

TEST_CASE("densa unitcell writes a complete curve with provenance", "[cli]") {
  const auto out = scratch() / "good.csv";
  const auto r = run_densa("unitcell --material copper --law harthong --path die --rho-max 0.9 "
                       "--points 20 --out " + out.string());
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto c = densa::io::read_curve_file(out.string());
  CHECK(c.rows.size() == 21);
  for (const char* key : {"tool", "version", "command", "law", "coefficients", "h_convention",
                          "rho0", "material", "lattice", "path", "seed"})
    CHECK(c.find_meta(key).has_value());
  CHECK(*c.find_meta("path") == "die");
  CHECK(c.column("rho").back() == Approx(0.9));
}

TEST_CASE("densa unitcell rejects bad input with a clear message", "[cli]") {
  expect_error("unitcell --material unobtainium", "unknown material 'unobtainium'");
  expect_error("unitcell --material unobtainium", "copper, lead");
  // The allowed values are the registry's rows, whatever laws it holds.
  expect_error("unitcell --law coulomb",
               "unknown law 'coulomb' (allowed: " + densa::laws::law_names() + ")");
  expect_error("unitcell --path shear", "--path: unknown value 'shear' (allowed: isostatic, die, custom)");
  expect_error("unitcell --law hooke --law-param kn", "--law-param 'kn' must be name=number");
  expect_error("unitcell --law hooke --law-param kn=1e5x", "--law-param 'kn=1e5x' must be name=number");
  expect_error("unitcell --law storakers --law-param kn=1", "law storakers has no parameter 'kn'");
  expect_error("unitcell --lattice hcp", "--lattice: unknown value 'hcp' (allowed: sc, bcc, fcc)");
  expect_error("unitcell --rho-max 0.5", "rho-max = 0.5 is outside the allowed range (0.523599, 1)");
  expect_error("unitcell --rho-max 1.0", "outside the allowed range");
  expect_error("unitcell --lattice fcc --rho-max 0.7", "(0.740480, 1)");
  expect_error("unitcell --sigma0-MPa -5", "sigma0 = -5000000");
  expect_error("unitcell --sigma0-MPa -5", "(0, inf) Pa");
  expect_error("unitcell --m 0.5", "m = 0.5");
  expect_error("unitcell --rho0 1.3", "--rho0 = 1.3 is outside the allowed range (0, 1)");
  expect_error("unitcell --material custom --sigma0-MPa 100", "--material custom needs all of");
  expect_error("unitcell --path custom --strain 1,0,0", "does not compress the cell");
  expect_error("unitcell --path custom --strain 1,0", "must be three numbers");
  expect_error("unitcell --h-convention delta/3",
               "--h-convention: unknown value 'delta/3' (allowed: delta/2, delta");
}

TEST_CASE("densa unitcell rejects malformed coefficient files", "[cli]") {
  const auto bad = scratch() / "bad_coeffs.json";
  std::ofstream(bad) << R"({"coefficients": {"a1": 0.8, "a2": "x"}})";
  expect_error("unitcell --coeffs " + bad.string(), "coefficients.a2 is missing or not a number");
  expect_error("unitcell --coeffs /nonexistent/c.json", "cannot open the coefficients file");
}

TEST_CASE("Volume-conserving options and coefficient files are checked", "[cli][volume]") {
  expect_error("unitcell --surface-fraction 0.5", "--surface-fraction needs --volume-conserving");
  expect_error("unitcell --volume-conserving --surface-fraction 1.5",
               "--surface-fraction = 1.5 is outside the allowed range [0, 1]");
  const auto vc = scratch() / "vc_coeffs.json";
  std::ofstream(vc) << R"({"coefficients": {"a1": 0.01, "a2": 3.7, "a3": 2.0, "b1": 9.0, "b2": 3.0,
    "rho0": 0.64, "p": 0.57}, "particles": "volume-conserving", "surface_fraction": 0.836})";
  // Coefficients fitted with volume-conserving particles hold only with them.
  expect_error("unitcell --coeffs " + vc.string(), "was fitted with volume-conserving particles: add --volume-conserving");
  expect_error("unitcell --volume-conserving --surface-fraction 0.5 --coeffs " + vc.string(),
               "--surface-fraction 0.5 contradicts");
  const auto bad = scratch() / "vc_bad.json";
  std::ofstream(bad) << R"({"coefficients": {"a1": 0.01, "a2": 3.7, "a3": 2.0, "b1": 9.0, "b2": 3.0,
    "rho0": 0.64, "p": -1}})";
  expect_error("unitcell --coeffs " + bad.string(), "coefficients.p = -1 is outside (0, 10]");
  // With them, the file runs and its surface fraction is recorded.
  const auto out = scratch() / "vc_curve.csv";
  const auto r = run_densa("unitcell --path die --rho-max 0.9 --points 10 --volume-conserving --coeffs " +
                           vc.string() + " --out " + out.string());
  INFO(r.output);
  REQUIRE(r.status == 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("# surface_fraction: 0.836"));
  CHECK_THAT(text, Catch::Contains("R_over_R0"));
}

TEST_CASE("densa without a subcommand or with --help", "[cli]") {
  CHECK(run_densa("").status != 0);
  const auto h = run_densa("unitcell --help");
  CHECK(h.status == 0);
  CHECK_THAT(h.output, Catch::Contains("--rho-max"));
}

TEST_CASE("densa hands the fitting commands to densa-fit, and says so when it is missing", "[cli]") {
  // Listed by densa, answered by densa-fit (its options are densa fit's own).
  const auto h = run_densa("--help");
  for (const char* c : {"fit", "validate", "calibrate", "unitcell", "compact", "voronoi"})
    CHECK_THAT(h.output, Catch::Contains(c));
  const auto f = run_densa("fit --help");
  CHECK(f.status == 0);
  CHECK_THAT(f.output, Catch::Contains("--data") && Catch::Contains("--solver"));
  // A densa alone in a folder cannot fit: exit 4 and a message naming the missing program.
  const auto alone = scratch() / "alone";
  fs::create_directories(alone);
  fs::copy_file(DENSA_BIN, alone / "densa", fs::copy_options::overwrite_existing);
  const auto r = run_program((alone / "densa").string(), "fit --help");
  CHECK(r.status == 4);
  CHECK_THAT(r.output, Catch::Contains("densa-fit") && Catch::Contains("cannot be started"));
  fs::remove_all(alone);
}

TEST_CASE("densa pack, compact and voronoi run and reject bad input", "[cli][dem]") {
  const auto dir = scratch();
  const auto pack = (dir / "p8.txt").string();
  auto r = run_densa("pack --count 8 --radius-mm 0.15 --density 0.3 --periodic --seed 4 --out " + pack);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto cells = (dir / "cells.csv").string();
  r = run_densa("voronoi --packing " + pack + " --out " + cells);
  REQUIRE(r.status == 0);
  const auto vc = densa::io::read_curve_file(cells);
  double sum = 0;
  for (double v : vc.column("cell_volume_m3")) sum += v;
  CHECK(sum == Approx(std::stod(*vc.find_meta("box_volume_m3"))).epsilon(1e-9));
  const auto curve = (dir / "c8.csv").string();
  r = run_densa("compact --packing " + pack + " --law storakers --rho-max 0.6 --strain-per-step 2e-5 --out " + curve);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto c = densa::io::read_curve_file(curve);
  CHECK(c.column("rho").back() >= 0.6);
  CHECK(c.find_meta("seed")->find("4") == 0);
  {  // the stage times: every stage named, and with "other" they make up the wall time
    CHECK(r.output.find("densa compact: time in forces") != std::string::npos);
    std::istringstream in(*c.find_meta("stage_seconds"));
    std::string name;
    double seconds = 0, total = 0;
    std::vector<std::string> names;
    while (in >> name >> seconds) {
      names.push_back(name);
      total += seconds;
      in.ignore(1);  // the comma
    }
    CHECK(names == std::vector<std::string>{"neighbours", "radii", "local_density", "forces", "boundary",
                                            "integration", "output", "other"});
    CHECK(total == Approx(std::stod(*c.find_meta("wall_seconds"))).margin(0.015));  // rounding
  }

  auto bad_packing = [&](const std::string& text, const std::string& message) {
    const auto f = (dir / "bad_packing.txt").string();
    std::ofstream(f) << text;
    expect_error("compact --packing " + f, message);
  };
  bad_packing("# box: 0 0 0 1 1 1\n", "empty packing");
  bad_packing("# box: 0 0 0 1 1 1\n0.5 0.5 0.5 -0.1\n", "radius -0.1 must be in (0, inf)");
  bad_packing("# box: 0 0 0 1 1 1\n0.5 0.5 0.5 0.2\n0.6 0.5 0.5 0.2\n", "overlap");
  bad_packing("# box: 0 0 0 1 1 1\n1.5 0.5 0.5 0.2\n", "not inside the box");
  bad_packing("# box: 0 0 0 1 1 1\n0.5 0.5 abc 0.2\n", "bad_packing.txt:2: expected four numbers");
  expect_error("compact --packing " + pack + " --law coulomb", "unknown law 'coulomb'");
  expect_error("compact --packing " + pack + " --boundary walls", "does not match");
  expect_error("compact --packing " + pack + " --rho-max 0.2", "must exceed the packing's density");
  expect_error("compact --packing /nonexistent.txt", "cannot open the packing file");
  expect_error("pack --count 10 --density 0.7", "density = 0.7 must be in (0, 0.6)");
  // 2000 spheres of 0.15 mm in the default 1 mm box: 28 times its volume (once, a packer that
  // never gave up).
  expect_error("pack --count 2000 --seed 3", "fill 28.3 of the 1 x 1 x 1 mm box");
  expect_error("compact --packing " + pack + " --friction 3",
               "friction = 3 is outside the allowed range [0, 2]");
  expect_error("compact --packing " + pack + " --skin 3", "skin = 3 is outside the allowed range (0, 2]");
  {  // the skin changes when positions are wrapped, so the output records it
    r = run_densa("compact --packing " + pack + " --law storakers --rho-max 0.6 --strain-per-step 2e-5 --skin 0.5 --out " +
                  curve);
    REQUIRE(r.status == 0);
    CHECK(densa::io::read_curve_file(curve).find_meta("options")->find(" skin=0.5 ") != std::string::npos);
  }
  expect_error("compact --packing " + pack + " --path die --cycle",
               "need a die between walls; the packing is periodic");
}

TEST_CASE("densa voronoi takes a compacted packing (spheres overlapping); compact refuses it",
          "[cli][dem][voronoi]") {
  const auto dir = scratch();
  // Simple cubic lattices of 1 mm spacing, R = 0.6 mm: each sphere overlaps its six neighbours
  // by 0.2 mm (and, walled, the walls by 0.1 mm). Every power cell is the lattice's 1 mm cube:
  // V = 1e-9 m^3, rho_local = 4/3 pi 0.6^3 = 0.9048 (both backends).
  struct Lattice {
    int n;
    bool periodic;
  };
  for (const auto& [n, periodic] : {Lattice{3, true}, Lattice{2, false}}) {
    for (const char* backend : {"voro++", "cgal"}) {
      CAPTURE(n, periodic, backend);
      const auto f = (dir / "lattice.txt").string();
      {
        std::ofstream out(f);
        out << "# box: 0 0 0 " << n * 1e-3 << " " << n * 1e-3 << " " << n * 1e-3 << "\n"
            << "# periodic: " << periodic << " " << periodic << " " << periodic << "\n";
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
              out << (i + 0.5) * 1e-3 << " " << (j + 0.5) * 1e-3 << " " << (k + 0.5) * 1e-3 << " 0.6e-3\n";
      }
      const auto cells = (dir / "lattice_cells.csv").string();
      auto r = run_densa("voronoi --packing " + f + " --out " + cells + " --backend " + backend);
      INFO(r.output);
      REQUIRE(r.status == 0);
      const auto vc = densa::io::read_curve_file(cells);
      const auto vol = vc.column("cell_volume_m3"), rho = vc.column("rho_local");
      REQUIRE(vol.size() == static_cast<std::size_t>(n * n * n));
      for (std::size_t i = 0; i < vol.size(); ++i) {
        CHECK(vol[i] == Approx(1e-9).epsilon(1e-9));
        CHECK(rho[i] == Approx(4.0 / 3.0 * M_PI * 0.216).epsilon(1e-9));
      }
      // compact starts from a packing that does not overlap (walled: the walls' cut, found first).
      expect_error("compact --packing " + f,
                   periodic ? "overlap by 0.333 of the smaller radius" : "is not inside the box");
    }
  }
  // A centre outside the walls stays refused.
  const auto f = (dir / "outside.txt").string();
  std::ofstream(f) << "# box: 0 0 0 1e-3 1e-3 1e-3\n0.5e-3 0.5e-3 0.5e-3 0.3e-3\n1.1e-3 0.5e-3 0.5e-3 0.3e-3\n";
  expect_error("voronoi --packing " + f, "not inside the box");
}

TEST_CASE("densa compact --cycle writes every phase: a phase column, the cycle's summary, VTK per phase",
          "[cli][dem][cycle]") {
  const auto dir = scratch();
  const auto pack = (dir / "w32.txt").string();
  auto r = run_densa("pack --count 32 --seed 4 --out " + pack);
  REQUIRE(r.status == 0);
  const auto curve = (dir / "cycle.csv").string();
  const auto vtk = dir / "vtk";
  r = run_densa("compact --packing " + pack + " --material lead --law harthong --path die --single-action "
                "--cycle --friction 0.3 --wall-friction 0.3 --rho-max 0.8 --strain-per-step 2e-5 --out " +
                curve + " --vtk " + vtk.string());
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("press cycle done"));
  const auto c = densa::io::read_curve_file(curve);
  const auto phase = c.column("phase");
  REQUIRE(!phase.empty());
  CHECK(phase.front() == 0);
  CHECK(phase.back() == 4);
  CHECK(std::count(phase.begin(), phase.end(), 2.0) > 0);
  CHECK(c.find_meta("cycle_released")->find("spring-back axial") != std::string::npos);
  CHECK(c.find_meta("options")->find("cycle=on") != std::string::npos);
  // 0.3 at full precision (17 significant digits), as in the checkpoint's key.
  CHECK(c.find_meta("options")->find("wall_friction=0.29999999999999999") != std::string::npos);
  CHECK(!c.column("friction_work_J").empty());
  for (const char* ph : {"compress", "unload", "done"}) {
    bool found = false;
    for (const auto& e : std::filesystem::directory_iterator(vtk))
      found = found || e.path().filename().string().rfind(std::string("particles_") + ph + "_", 0) == 0;
    INFO(ph);
    CHECK(found);
  }
}

TEST_CASE("densa fe-reference rejects bad input before running the solver", "[cli][fe]") {
  expect_error("fe-reference --path shear", "--path: unknown value 'shear' (allowed: isostatic, die)");
  expect_error("fe-reference --m 0", "m = 0");
  expect_error("fe-reference --rho-max 0.999", "outside the allowed range");
  expect_error("fe-reference --rho-max 0.5", "outside the allowed range");
  expect_error("fe-reference --mesh-size R/x", "--mesh-size 'R/x' must be 'R/N'");
  expect_error("fe-reference --m 1", "m = 1 must be > 1");
}

TEST_CASE("densa calibrate refuses bad or meaningless material data before any solver run", "[cli]") {
  const std::string alu = "calibrate --material custom --name alu --sigma0-MPa 180 --E-GPa 70 --density 2700";
  expect_error(alu + " --m 4.5 --nu 0.5", "nu = 0.5");
  expect_error(alu + " --m 4.5 --nu 0.55", "nu = 0.55");
  expect_error(alu + " --m 1 --nu 0.33", "m = 1 must be > 1");
  expect_error(alu + " --m 0.9 --nu 0.33", "m = 0.9");
  expect_error("calibrate --material custom --name soft --sigma0-MPa 180 --E-GPa 2 --m 4.5 --nu 0.33",
               "E / sigma0 = 11.11 is below the elastic-plastic range");
  expect_error("calibrate --material custom --sigma0-MPa 180 --E-GPa 70 --m 4.5 --nu 0.33",
               "--name NAME is needed for a custom material");
  expect_error("calibrate --material lead --sigma0-MPa 30", "--name NAME is needed for 'lead' modified");
  expect_error(alu + " --m 4.5 --nu 0.33 --mesh-study R/8", "--mesh-study = 0.125 is outside the allowed range");
  expect_error("calibrate --material custom --name 'a b' --sigma0-MPa 180 --E-GPa 70 --m 4.5 --nu 0.33",
               "must be letters, digits");
}

TEST_CASE("densa validate chooses its references by metadata and rejects bad input", "[cli]") {
  // Small reference files: the command stops at the references, before the fit or any DEM run.
  auto reference = [](const std::string& name, const std::string& material, const std::string& path) {
    const auto f = (scratch() / name).string();
    std::ofstream(f) << "# source: test\n# material: " << material
                     << "\n# sigma0_MPa: 20.5\n# m: 4.17\n# E_GPa: 16\n# nu: 0.44\n# lattice: sc\n"
                     << "# path: " << path << "\nrho,szz_MPa\n0.6,1\n0.7,2\n";
    return f;
  };
  const auto die = reference("ref_lead_die.csv", "lead", "die");
  const auto iso_copper = reference("ref_copper_iso.csv", "copper", "isostatic");
  expect_error("validate --material lead --data " + die, "no isostatic reference curve for 'lead'");
  expect_error("validate --material lead --data " + die, "ref_lead_die.csv");
  expect_error("validate --material lead --data " + iso_copper + " " + die,
               "ref_copper_iso.csv: reference curve of material 'copper', not of --material 'lead'");
  expect_error("validate --seeds 0", "--seeds = 0 is outside the allowed range [1, inf)");
  expect_error("validate --wall-friction 0", "--wall-friction = 0 is outside the allowed range (0, 2]");
}
