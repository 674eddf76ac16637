// Binding: turns a parsed rule file into a RuleSet against a dataset's columns.
// Everything is checked before any data is read, and every problem is reported
// (codes: unknown-name, unknown-function, wrong-arity, bad-index, index-out-of-range,
// wrong-index-count, not-a-condition, type-mismatch, duplicate-label, duplicate-name,
// param-not-constant, unknown-param, duplicate-metric, not-numeric, no-requirements).
//
// Name resolution, innermost first: lets, params, then dataset columns. Indexed
// families resolve to canonical columns (docs/datasets.md):
//   Gamma[i][j][k] -> Gamma_<M>_<J>_<K>     Coupling[m][d] -> Coupling_<M>_<D>
//   f[m], fd[m], zeta[m], Impurity[m] -> f_<M>, ...
// with indices 1..6 or DOF names TX..RZ; when a dataset uses numeric suffixes
// (Gamma_5_1_5) those are accepted too.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/diag/diagnostic.hpp"
#include "engine/expr/bound.hpp"
#include "grammar/parser.hpp"

namespace mountscreen::expr {

struct ColumnInfo {
  std::string name;
  bool numeric = true;  // DOUBLE, FLOAT, integers, booleans; strings are not
};

struct BindOptions {
  std::map<std::string, double> overrides;  // --set NAME=VALUE
  std::string default_metric = "VDV";
};

struct BindResult {
  std::optional<RuleSet> rules;  // present when there is no error
  Diagnostics diagnostics;
};

BindResult bind(const grammar::RuleFile& file, const std::vector<ColumnInfo>& columns,
                const BindOptions& options = {});

// Binds what parsed, even when some lines did not: the diagnostics are the syntax
// errors of `parsed` followed by the binding errors of the statements that did parse
// (uses of what a failed line declared are not reported again); `rules` is present
// only when there is neither.
BindResult bind(const grammar::ParseResult& parsed, const std::vector<ColumnInfo>& columns,
                const BindOptions& options = {});

// The column an indexed family resolves to, e.g. ("Gamma", {5,1,5}) -> "Gamma_RY_TX_RY";
// empty for a name that is not a family. Indices are 1-based.
std::string family_column(const std::string& family, const std::vector<int>& indices);

}  // namespace mountscreen::expr
