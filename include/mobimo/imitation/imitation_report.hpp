#pragma once
// HTML report of an imitation run: the summary table (seed Table 2.1 layout) and inline SVG plots
// of the hand and foot errors over frames (Figs. 2.9, 2.10), the human vs robot CoM offset
// (Fig. 2.11), the support phases and the per-frame latency. Self-contained (no scripts, no
// external files).
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <string>
#include <vector>

namespace mobimo::imitation {

/// The report as HTML text; `title` names the recording.
std::string imitationReportHtml(const std::string& title, const std::vector<FrameResult>& frames,
                                const ImitationSummary& summary);
/// Writes the report to `path`; throws ImitationError when it cannot be written.
void writeImitationReport(const std::string& path, const std::string& title,
                          const std::vector<FrameResult>& frames, const ImitationSummary& summary);

}  // namespace mobimo::imitation
