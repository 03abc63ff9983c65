// The materials file as densa calibrate writes it: a material and its coefficients added to a
// user's file without touching the rest, read back to the bit, and bad files refused.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "dem/common/error.hpp"
#include "dem/io/material_db.hpp"
#include "support/files.hpp"

using namespace densa;
namespace fs = std::filesystem;

TEST_CASE("save_material adds or replaces one material and keeps the file's other text", "[io]") {
  const fs::path dir = fs::temp_directory_path() / "densa_test_material_db";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "mine.toml").string();
  std::ofstream(file) << "# my powders\n[iron]  # sponge iron\nsigma0 = 250e6\nm = 4.0\nE = 200e9\n"
                         "nu = 0.29\ndensity = 7870.0\n";
  const Material alu{"alu", 180e6, 4.5, 70e9, 0.33, 2700.0, "test, \"quoted\""};
  io::CoeffsFile c;
  c.coeffs = {0.1 / 3, 3.7, 5.2, 7.6, 6.25, 0.3125};
  c.provenance["tool"] = "test";
  io::save_material(file, "alu", alu, &c);
  const std::string text = test::read_text(file);
  CHECK_THAT(text, Catch::Contains("# my powders\n[iron]  # sponge iron\n"));
  CHECK(io::load_material("iron", file).sigma0 == 250e6);
  const auto back = io::load_material("alu", file);
  CHECK(back.m == 4.5);
  CHECK(back.source == alu.source);
  const auto k = io::load_material_coeffs("alu", file);
  REQUIRE(k);
  CHECK(k->coeffs.a1 == 0.1 / 3);  // 17 digits: the same double
  CHECK(k->coeffs.rho0 == 0.3125);
  CHECK(k->provenance.at("tool") == "test");
  CHECK_FALSE(io::load_material_coeffs("iron", file));

  // Again with other coefficients: one alu, the new numbers, iron untouched.
  c.coeffs.a2 = 4.0;
  io::save_material(file, "alu", alu, &c);
  const std::string twice = test::read_text(file);
  CHECK(twice.find("[alu]") == twice.rfind("[alu]"));
  CHECK(io::load_material_coeffs("alu", file)->coeffs.a2 == 4.0);
  CHECK(io::load_material("iron", file).m == 4.0);

  // Without coefficients the material's old [alu.harthong] goes too.
  io::save_material(file, "alu", alu, nullptr);
  CHECK_FALSE(io::load_material_coeffs("alu", file));

  // A file that is not TOML is refused and left as it was; a bad name is refused.
  const std::string broken = (dir / "broken.toml").string();
  std::ofstream(broken) << "[iron\nsigma0 = \n";
  CHECK_THROWS_AS(io::save_material(broken, "alu", alu, &c), InputError);
  CHECK(test::read_text(broken) == "[iron\nsigma0 = \n");
  CHECK_THROWS_WITH(io::save_material(file, "a.b", alu, &c), Catch::Contains("must be letters"));
  // A bad coefficient in the table is named with the file and the table.
  std::ofstream(dir / "badk.toml") << "[x]\nsigma0 = 1e8\nm = 4\nE = 1e11\nnu = 0.3\ndensity = 1\n"
                                      "[x.harthong.coefficients]\na1 = 1\na2 = 1\na3 = 1\nb1 = 1\nb2 = 1\nrho0 = 1.5\n";
  CHECK_THROWS_WITH(io::load_material_coeffs("x", (dir / "badk.toml").string()),
                    Catch::Contains("[x.harthong]: rho0 = 1.5 is outside (0, 1)"));
}
