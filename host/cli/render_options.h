// The options of how to render a scene, declared once: the overrides of scene keys
// (SPEC §4: --bricks, --size, --slice-spacing, ...) and the render settings (--method,
// --device, --vector-width, ...). `dtvr render` and `dtvr orbit` take all of them;
// dtvr-bench and dtvr-micro take the ones they share with dtvr from here, so a name,
// range or help text is written in one place.
#pragma once
#include <string>
#include <vector>

#include "host/cli/options.h"

namespace dtvr {

// Every render option, in the order of `dtvr --help`.
const std::vector<OptionSpec>& render_options();

// The render options named (e.g. {"--size", "--device"}), in that order; an unknown name
// is a programming error (std::logic_error).
std::vector<OptionSpec> render_options(const std::vector<std::string>& names);

}  // namespace dtvr
