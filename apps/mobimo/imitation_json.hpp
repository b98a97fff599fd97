#pragma once
// The `mobimo imitate --json` fields of a summary, shared by `imitate` and `bench imitation`.
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <nlohmann/json.hpp>

namespace mobimo::cli {

/// Defined in imitate_command.cpp.
nlohmann::json imitationSummaryJson(const imitation::ImitationSummary& summary);

}  // namespace mobimo::cli
