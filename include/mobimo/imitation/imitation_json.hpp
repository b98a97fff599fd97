#pragma once
// JSON forms of the imitation results: the `mobimo imitate --json` object of a summary and the
// `mobimo bench imitation --json` object of a benchmark (keys documented in docs/imitation.md).
#include <mobimo/imitation/imitation_benchmark.hpp>
#include <mobimo/imitation/imitation_summary.hpp>

#include <nlohmann/json.hpp>

namespace mobimo::imitation {

/// The summary's fields and "error_definitions" (what each error field measures).
nlohmann::json toJson(const ImitationSummary& summary);
/// The benchmark: data, repeat, recordings (per file the improved variant's fields, and
/// frame_by_frame and seed objects), timing, error_definitions and live.
nlohmann::json toJson(const ImitationBenchmark& benchmark);

}  // namespace mobimo::imitation
