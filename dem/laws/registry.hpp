#pragma once
// The one registration table of normal contact laws. Adding a law: one header in dem/laws/
// with its traits struct (law.hpp lists what it provides; `NormalLaw` below checks it at
// compile time), one row in `Laws`, one test file in tests/laws/. The engine, the unit cell,
// the fit, the CLI and the provenance all reach the laws through this file.
#include <array>
#include <concepts>
#include <cstddef>
#include <cstring>
#include <optional>
#include <tuple>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "dem/laws/contact_geometry.hpp"
#include "dem/laws/harthong.hpp"
#include "dem/laws/hertz.hpp"
#include "dem/laws/hooke.hpp"
#include "dem/laws/law.hpp"
#include "dem/laws/storakers.hpp"

namespace densa::laws {

template <class... L>
struct LawList {};

// The table: one row per law, in the order of --help.
using Laws = LawList<Hertz, Storakers, Harthong, Hooke>;

// What mixing hands every law (model/law_spec.hpp fills it from the material and the options):
// equal materials on both sides, walls by the mirror rule.
template <class T>
struct LawInputs {
  double sigma0 = 0.0;  // hardening stress [Pa]
  double m = 0.0;       // hardening exponent
  double e_star = 0.0;  // effective modulus of the pair [Pa]
  HarthongCoeffs<T> coeffs{};  // Harthong coefficients for this material
  HConvention h_convention = HConvention::half_overlap;
  double rho_cap = kDefaultRhoCap;
  // The law's own parameters as given (names checked against its `parameters` trait).
  std::vector<std::pair<std::string, double>> given;

  // A parameter's value: as given, or its default.
  double parameter(const ParameterSpec& spec) const {
    for (const auto& [name, value] : given)
      if (name == spec.name) return value;
    return spec.default_value;
  }
};

// The law's own parameters (none unless its row declares `parameters`).
template <class L>
constexpr auto parameters_of() {
  if constexpr (requires { L::parameters; })
    return L::parameters;
  else
    return std::array<ParameterSpec, 0>{};
}

template <class L>
concept NormalLaw =
    requires(const ContactGeometry<double>& g, double rho,
             const typename L::template Params<double>& p,
             typename L::template State<double>& s) {
      { L::name } -> std::convertible_to<const char*>;
      { L::summary } -> std::convertible_to<const char*>;
      { L::reads_rho } -> std::convertible_to<bool>;
      { L::incremental } -> std::convertible_to<bool>;
      { L::template mix<double>(LawInputs<double>{}) }
          -> std::same_as<typename L::template Params<double>>;
      { L::evaluate(g, rho, p, s) } -> std::same_as<LawOutput<double>>;
      { L::rho_threshold(p) } -> std::convertible_to<double>;
      { L::describe(p, 8) } -> std::same_as<Description>;
      { L::contact_radius(g, p, s) } -> std::same_as<double>;
    } &&
    std::is_trivially_copyable_v<typename L::template State<double>> &&
    sizeof(typename L::template State<double>) <= sizeof(StateSlot) &&
    (!L::incremental ||
     requires(const typename L::template Params<double>& p,
              const typename L::template State<double>& s) {
       { L::per_overlap(p) } -> std::convertible_to<double>;
       { L::loading_slope(0.0, 0.0, 1.0, p) } -> std::same_as<std::pair<double, bool>>;
       { L::path_force(s, 0.0, 1.0, p) } -> std::same_as<double>;
       s.h_max;  // largest indentation and the loading force there
       s.f_max;
       p.sigma0;  // the quadrature's force scale
     });

namespace detail {
template <class T, class List>
struct ModelOf;
template <class T, class... L>
struct ModelOf<T, LawList<L...>> {
  static_assert((NormalLaw<L> && ...), "a law in the table lacks a trait (see law.hpp)");
  using type = std::variant<typename L::template Params<T>...>;
  static constexpr std::size_t count = sizeof...(L);
};
template <class Target, class List>
struct IndexOf;
template <class Target, class... L>
struct IndexOf<Target, LawList<L...>> {
  static constexpr std::size_t value = [] {
    std::size_t i = 0, found = sizeof...(L);
    ((std::is_same_v<Target, L> ? (found = i, ++i) : ++i), ...);
    return found;
  }();
  static_assert(value < sizeof...(L), "not a law of the table");
};
// Calls f(Row{}) for the law at `index` (the last row for an index past the end, which a
// LawKind from the table never is).
template <std::size_t I, class F, class... L>
decltype(auto) with_law_at(std::size_t index, F&& f, LawList<L...> list) {
  using Row = std::tuple_element_t<I, std::tuple<L...>>;
  if constexpr (I + 1 == sizeof...(L)) {
    return f(Row{});
  } else {
    if (index == I) return f(Row{});
    return with_law_at<I + 1>(index, std::forward<F>(f), list);
  }
}
}  // namespace detail

// The parameters of one law, chosen at run time, dispatched at compile time.
template <class T>
using LawModel = typename detail::ModelOf<T, Laws>::type;
inline constexpr std::size_t kLawCount = detail::ModelOf<double, Laws>::count;

// A law as a value: its row in the table.
struct LawKind {
  std::size_t index = 0;
  constexpr bool operator==(const LawKind&) const = default;
};
template <class L>
inline constexpr LawKind kind_of{detail::IndexOf<L, Laws>::value};

// f(L{}) for the law of `kind` (one branch per row, no casts).
template <class F>
decltype(auto) with_law(LawKind kind, F&& f) {
  return detail::with_law_at<0>(kind.index, std::forward<F>(f), Laws{});
}

// f(L{}, params) for the law whose parameters `model` holds.
template <class T, class F>
decltype(auto) visit_law(const LawModel<T>& model, F&& f) {
  return with_law(LawKind{model.index()}, [&](auto law) -> decltype(auto) {
    using L = decltype(law);
    return f(law, std::get<typename L::template Params<T>>(model));
  });
}

// The law of `kind` mixed from the inputs.
template <class T>
LawModel<T> make_model(LawKind kind, const LawInputs<T>& in) {
  return with_law(kind, [&](auto law) {
    using L = decltype(law);
    return LawModel<T>(L::template mix<T>(in));
  });
}

struct LawInfo {
  const char* name;     // the CLI and file spelling
  const char* summary;  // one line for --help
  bool reads_rho;       // needs the Voronoi local solid fraction
  std::vector<ParameterSpec> parameters;  // the law's own (--law-param)
};
inline LawInfo law_info(LawKind k) {
  return with_law(k, [](auto law) {
    using L = decltype(law);
    const auto specs = parameters_of<L>();
    return LawInfo{L::name, L::summary, L::reads_rho, {specs.begin(), specs.end()}};
  });
}

inline std::optional<LawKind> law_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kLawCount; ++i)
    if (name == law_info(LawKind{i}).name) return LawKind{i};
  return std::nullopt;
}

// "hertz, storakers, harthong": for error messages naming the allowed values.
inline std::string law_names() {
  std::string s;
  for (std::size_t i = 0; i < kLawCount; ++i) {
    if (!s.empty()) s += ", ";
    s += law_info(LawKind{i}).name;
  }
  return s;
}

// Whether a law keeps a per-contact state (Storakers, Harthong; not Hertz, Hooke): only then
// does the engine store one beside each contact.
template <class Law>
inline constexpr bool has_state = !std::is_empty_v<typename Law::template State<double>>;

// A law's per-contact state in and out of the engine's slot (a zeroed slot is a new contact).
template <class S>
S load_state(const StateSlot& slot) {
  S s;
  std::memcpy(static_cast<void*>(&s), slot.data(), sizeof(S));
  return s;
}
template <class S>
void store_state(StateSlot& slot, const S& s) {
  std::memcpy(slot.data(), static_cast<const void*>(&s), sizeof(S));
}

}  // namespace densa::laws
