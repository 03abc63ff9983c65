// Curve files: round trip, metadata, and clear errors on malformed input.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "dem/common/error.hpp"
#include "dem/io/coeffs_file.hpp"
#include "dem/io/curve_file.hpp"

using namespace densa;
using namespace densa::io;

namespace {
std::string message_of(const std::string& text) {
  try {
    parse_curve_text(text, "f.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST_CASE("Curve files round-trip values and metadata", "[io]") {
  CurveFile c;
  c.meta = {{"tool", "test"}, {"law", "harthong"}};
  c.columns = {"rho", "sxx_MPa"};
  c.rows = {{0.5236, 0.0}, {0.6, 12.3456789012}};
  const auto dir = std::filesystem::temp_directory_path() / "densa_test_io";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "c.csv").string();
  write_curve_file(path, c);
  CHECK_FALSE(std::filesystem::exists(path + ".part"));
  const auto r = read_curve_file(path);
  CHECK(r.meta == c.meta);
  CHECK(r.columns == c.columns);
  REQUIRE(r.rows.size() == 2);
  CHECK(r.rows[1][1] == Approx(12.3456789012).epsilon(1e-10));
  CHECK(r.column("sxx_MPa")[1] == r.rows[1][1]);
  CHECK_THROWS_AS(r.column("szz_MPa"), InputError);
}

TEST_CASE("Malformed curve files name the file, line and column", "[io]") {
  CHECK_THAT(message_of("rho,p_MPa\n0.5,1\n0.6\n"), Catch::Contains("f.csv:3") &&
                                                         Catch::Contains("1 fields"));
  CHECK_THAT(message_of("rho,p_MPa\n0.5,abc\n"),
             Catch::Contains("f.csv:2") && Catch::Contains("'p_MPa'") && Catch::Contains("abc"));
  CHECK_THAT(message_of("rho,p_MPa\n0.5,nan\n"), Catch::Contains("not a finite number"));
  CHECK_THAT(message_of("rho,p_MPa\n0.5,inf\n"), Catch::Contains("not a finite number"));
  CHECK_THAT(message_of("rho,rho\n0.5,1\n"), Catch::Contains("appears twice"));
  CHECK_THAT(message_of("0.5,1\n0.6,2\n"), Catch::Contains("header line"));
  CHECK_THAT(message_of("# tool: x\n"), Catch::Contains("no header"));
  CHECK_THAT(message_of("rho,p_MPa\n"), Catch::Contains("no data"));
  CHECK_THAT(message_of("# : v\nrho\n1\n"), Catch::Contains("f.csv:1"));
  CHECK_THAT(message_of("rho,,p\n1,2,3\n"), Catch::Contains("no name"));
  CHECK_THROWS_AS(read_curve_file("/nonexistent/x.csv"), InputError);
}

TEST_CASE("Writing into a missing folder fails without leaving a file", "[io]") {
  CurveFile c;
  c.columns = {"rho"};
  c.rows = {{0.5}};
  CHECK_THROWS_AS(write_curve_file("/nonexistent_dir_densa/x.csv", c), InputError);
}

namespace {
// A curve whose second data row holds `bad` in column p_MPa.
CurveFile curve_with(double bad) {
  CurveFile c;
  c.meta = {{"tool", "test"}};
  c.columns = {"rho", "p_MPa"};
  c.rows = {{0.5, 1.0}, {0.6, bad}, {0.7, 3.0}};
  return c;
}
std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "densa_test_io";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::filesystem::remove(p);
  std::filesystem::remove(p.string() + ".part");
  return p;
}
std::string write_error(const std::string& path, const CurveFile& c) {
  try {
    write_curve_file(path, c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

// The reader refuses non-finite values, so the writer must too (or Densa writes files it
// cannot read back).
TEST_CASE("Writing a NaN is refused, naming the file, column, data row and value", "[io]") {
  const std::string path = scratch("nan.csv").string();
  CHECK_THAT(write_error(path, curve_with(std::nan(""))),
             Catch::StartsWith(path + ":") && Catch::Contains("column 'p_MPa'") &&
                 Catch::Contains("data row 2:") && Catch::Contains("nan is not a finite number"));
}

TEST_CASE("Writing an infinity is refused, naming the file, column, data row and value", "[io]") {
  const std::string path = scratch("inf.csv").string();
  CHECK_THAT(write_error(path, curve_with(-std::numeric_limits<double>::infinity())),
             Catch::StartsWith(path + ":") && Catch::Contains("column 'p_MPa'") &&
                 Catch::Contains("data row 2:") && Catch::Contains("-inf is not a finite number"));
  auto c = curve_with(1.0);
  c.rows[0][0] = std::numeric_limits<double>::infinity();  // first row, first column
  CHECK_THAT(write_error(path, c), Catch::Contains("column 'rho', data row 1: inf"));
}

TEST_CASE("A refused write leaves no file, no .part, and an existing file untouched", "[io]") {
  const auto path = scratch("refused.csv");
  CHECK_THROWS_AS(write_curve_file(path.string(), curve_with(std::nan(""))), InputError);
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_FALSE(std::filesystem::exists(path.string() + ".part"));
  // A good file already there stays as it was.
  write_curve_file(path.string(), curve_with(2.0));
  CHECK_THROWS_AS(write_curve_file(path.string(), curve_with(std::nan(""))), InputError);
  CHECK_FALSE(std::filesystem::exists(path.string() + ".part"));
  const auto back = read_curve_file(path.string());
  REQUIRE(back.rows.size() == 3);
  CHECK(back.rows[1][1] == 2.0);
}

TEST_CASE("Coefficient files are read and checked", "[io]") {
  const auto f = parse_coeffs_text(
      R"({"law":"harthong","h_convention":"delta/2","coefficients":{"a1":0.8,"a2":4.7,"a3":13.2,"b1":1.96,"b2":8,"rho0":0.52}})",
      "c.json");
  CHECK(f.coeffs.a3 == 13.2);
  CHECK(f.h_convention == laws::HConvention::half_overlap);
  CHECK_THROWS_WITH(parse_coeffs_text(R"({"coefficients":{"a1":1}})", "c.json"),
                    Catch::Contains("coefficients.a2"));
  CHECK_THROWS_WITH(
      parse_coeffs_text(
          R"({"coefficients":{"a1":0.8,"a2":4.7,"a3":13.2,"b1":1.96,"b2":8,"rho0":1.2}})", "c.json"),
      Catch::Contains("outside (0, 1)"));
  CHECK_THROWS_WITH(parse_coeffs_text("{not json", "c.json"), Catch::Contains("not valid JSON"));
  CHECK_THROWS_WITH(parse_coeffs_text(R"({"law":"hertz","coefficients":{}})", "c.json"),
                    Catch::Contains("only harthong"));
}

TEST_CASE("Text files come back byte for byte; a missing file or a folder is told", "[io]") {
  const auto dir = std::filesystem::temp_directory_path() / "densa_test_text";
  std::filesystem::create_directories(dir);
  // Every byte value (NUL included), empty, and larger than a stream's buffer.
  std::string big;
  for (unsigned i = 0; i < 300000; ++i) big += static_cast<char>((i * 7919u) % 256u);
  for (const std::string& text : {std::string(), std::string("one line\n"), big}) {
    const std::string path = (dir / "t.txt").string();
    write_text_atomic(path, text);
    const auto back = read_text_file(path);
    REQUIRE(back);
    CHECK(back->size() == text.size());
    CHECK(*back == text);
  }
  // A file that tells no size (procfs says 0): read to its end, the string grown as it comes.
  {
    std::ifstream in("/proc/self/cmdline", std::ios::binary);
    const std::string expected{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    REQUIRE(expected.size() > 1);
    CHECK(read_text_file("/proc/self/cmdline").value_or("") == expected);
  }
  CHECK_FALSE(read_text_file((dir / "absent.txt").string()));
  CHECK_THROWS_WITH(read_text_file(dir.string()), Catch::Contains("read failed"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("A mapped text file reads as the file; a writer in pieces writes it whole or not at all",
          "[io]") {
  const auto dir = std::filesystem::temp_directory_path() / "densa_test_text_view";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "t.txt").string();
  std::string big;
  for (unsigned i = 0; i < 300000; ++i) big += static_cast<char>((i * 7919u) % 256u);
  // Pieces of every size around the writer's 64 kB buffer: short ones, one of 70 kB, the rest.
  for (const std::string& text : {std::string(), std::string("one line\n"), big}) {
    {
      AtomicTextWriter w(path);
      std::size_t at = 0;
      for (const std::size_t piece : {std::size_t{1}, std::size_t{1000}, std::size_t{70000}, std::size_t{3}}) {
        const std::size_t n = std::min(piece, text.size() - at);
        w.append(std::string_view(text).substr(at, n));
        at += n;
      }
      w.append(std::string_view(text).substr(at));
      w.commit();
    }
    CHECK_FALSE(std::filesystem::exists(path + ".part"));
    CHECK(read_text_file(path).value_or("?") == text);
    const auto view = TextView::open(path);  // mapped (an empty file is read instead)
    REQUIRE(view);
    CHECK(view->text() == text);
  }
  // Not committed (an error part-way): the .part file goes, the last complete file stays.
  {
    AtomicTextWriter w(path);
    w.append(big);
    CHECK(std::filesystem::exists(path + ".part"));
  }
  CHECK_FALSE(std::filesystem::exists(path + ".part"));
  CHECK(read_text_file(path).value_or("?") == big);
  // A file that cannot be mapped (procfs reports no size) is read instead.
  {
    std::ifstream in("/proc/self/cmdline", std::ios::binary);
    const std::string expected{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const auto view = TextView::open("/proc/self/cmdline");
    REQUIRE(view);
    CHECK(view->text() == expected);
  }
  CHECK_FALSE(TextView::open((dir / "absent.txt").string()));
  CHECK_THROWS_WITH(AtomicTextWriter((dir / "no" / "t.txt").string()), Catch::Contains("does not exist"));
  std::filesystem::remove_all(dir);
}
