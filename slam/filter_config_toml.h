// Reads FilterConfig from TOML: the [slam] table and its sub-tables [slam.motion],
// [slam.matcher], [slam.beams], [slam.laser]; keys are the FilterConfig field names (README.md
// lists them). Other top-level tables belong to other components and are left alone; an unknown key
// inside a slam table, or a value of the wrong type, is an error naming it. Missing keys keep the
// value already in `config`, so a file states only what it changes.
#pragma once

#include <string>
#include <string_view>

#include "common/result.h"
#include "slam/filter_config.h"

namespace doa::slam {

Status ApplyFilterConfigToml(std::string_view toml_text, std::string_view source_name,
                             FilterConfig& config);
Status LoadFilterConfigFile(const std::string& path, FilterConfig& config);

// Every field as the [slam] tables that ApplyFilterConfigToml reads back to the same config
// (numbers written exactly): how a training run records its operating point, and what tests
// compare to show which field differs.
std::string FormatFilterConfigToml(const FilterConfig& config);

}  // namespace doa::slam
