#pragma once
// Internal: GDF files through BioSig (gdf.cpp).
#include <string>
#include <vector>

#include "mobimo/bci/signal.hpp"

namespace mobimo::bci {
/// Header and events; with `raw`, also every channel's samples (physical units, row per channel).
RecordingInfo readGdf(const std::string& path, std::vector<std::vector<double>>* raw);
}  // namespace mobimo::bci
