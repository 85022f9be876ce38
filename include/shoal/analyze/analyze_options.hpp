#pragma once
/// \brief The one description of `shoal analyze`'s options (the struct is
/// analysis::AnalyzeOptions): key (the config key of an [analyze] table and the flag), type,
/// default, range, units, help.
#include <vector>

#include "shoal/analyze/analyze.hpp"
#include "shoal/options/option.hpp"

namespace shoal {

/// In the order of the help and of config.toml's [analyze] table; the input is command line only.
const std::vector<options::Option<analysis::AnalyzeOptions>>& analyze_options();

/// Checks every value in its range, and together (--from before --to, a turn window for
/// --turn-fish and --turn-cluster); not the input, which analyze() opens. Throws UsageError.
void validate_analyze_options(const analysis::AnalyzeOptions& options);

}  // namespace shoal
