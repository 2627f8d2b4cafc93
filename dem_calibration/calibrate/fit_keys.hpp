#pragma once
// The card keys the calibration can fit, with their default bounds, and the parsing of the
// command line's --fit, --fix and --bound against them and against the start card.
#include <string>
#include <vector>

#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_parameters.hpp"

namespace suffusion::calibration {

/// One fitted key: where it lives in the parameters and the box it is searched in.
struct FittedKey {
  std::string name;
  double material::ChangHicherParameters::*member = nullptr;
  double lower = 0, upper = 0;
};

/// Every key that may be fitted (`e_ref`, `lambda`, ..., `contact_density`), default bounds.
const std::vector<FittedKey>& fittable_keys();

/// A key that follows a fitted one (--tie KEY=FITTED): it takes the fitted key's value.
struct TiedKey {
  std::string name, follows;
  double material::ChangHicherParameters::*member = nullptr;
  std::size_t source = 0;  ///< index of the followed key among the fitted ones
};

/// The default fit: e_ref, lambda, phi_mu_deg, m, kp_over_kn, with phi_0_deg tied to phi_mu_deg.
/// Why the tie: the law sees e_ref, λ and Φ_μ only through tan Φ_p = (e_c/e)^m tan Φ_μ, so
/// (e_ref, λ, tan Φ_μ) → (s e_ref, s λ, s^−m tan Φ_μ) changes no response (erosion included):
/// with Φ_0 free the fit has a valley of exact solutions. That family always holds exactly one
/// card with Φ_0 = Φ_μ (s = (tan Φ_μ / tan Φ_0)^(1/m)), so the tie loses nothing, and it makes
/// e_c the law's critical-state void ratio (zero dilatancy where tan Φ_p = tan Φ_0).
std::vector<std::string> default_fitted_keys();
std::vector<std::string> default_tied_keys();

/// The keys named by --fit (comma-separated, possibly over several occurrences; not empty), with the default
/// bounds overridden by --bound KEY=LOW:HIGH. Throws InputError for an unknown or repeated key, a
/// malformed bound, a bound on a key not fitted, or bounds that exclude the start value.
std::vector<FittedKey> select_fitted_keys(const std::vector<std::string>& fit, const std::vector<std::string>& bounds,
                                          const material::ChangHicherParameters& start);

/// The ties of --tie KEY=FITTED (KEY fittable, neither fitted nor fixed; FITTED fitted).
/// Throws InputError naming the key otherwise.
std::vector<TiedKey> select_tied_keys(const std::vector<std::string>& ties, const std::vector<FittedKey>& fitted,
                                      const std::vector<std::string>& fixed_names);

/// A warning when the fit is exactly degenerate (e_ref, lambda and phi_mu_deg all fitted while
/// phi_0_deg is free), empty otherwise.
std::string degeneracy_warning(const std::vector<FittedKey>& fitted, const std::vector<TiedKey>& tied);

/// The start card with --fix KEY=VALUE applied (any key of a Chang–Hicher card; the result is
/// validated as a card, so an out-of-range value is named). Throws InputError for an unknown key,
/// a malformed entry or a key that is also fitted, CardError for a value the card rejects.
material::ChangHicherParameters apply_fixed_keys(const material::ChangHicherParameters& start,
                                                 const std::vector<std::string>& fixes,
                                                 const std::vector<std::string>& fitted_names);

/// `card` with the fitted keys at `x` (one value per key) and the tied keys following them.
material::ChangHicherParameters with_fitted_values(const material::ChangHicherParameters& card,
                                                   const std::vector<FittedKey>& keys,
                                                   const std::vector<TiedKey>& tied, const double* x);

/// The names given to --fix (to know which state keys the user has set).
std::vector<std::string> fixed_key_names(const std::vector<std::string>& fixes);

}  // namespace suffusion::calibration
