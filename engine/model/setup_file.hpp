// Setup files (TOML): one powertrain on its mounts. Format: docs/setup-file.md.
#pragma once

#include <string>
#include <string_view>

#include "engine/model/setup.hpp"

namespace mountscreen {

// Parses and validates a setup. `source_name` is used in diagnostics.
// Throws InputError with every problem found (codes setup-*), positioned by line
// and column; plausibility warnings of a valid setup go to Setup::warnings.
Setup parse_setup(std::string_view text, std::string_view source_name);

// Warnings (severity warning, codes setup-implausible-*) for a valid setup whose
// values look like a unit mistake: a mass outside 10..2000 kg, a principal radius of
// gyration sqrt(I/m) outside 0.02..2 m, a mount farther than 3 m from the CG, an
// undamped natural frequency outside 0.5..100 Hz. parse_setup() stores them in
// Setup::warnings.
Diagnostics plausibility_warnings(const Setup& setup);

// Reads `path` and parses it; an unreadable file is error[setup-unreadable].
Setup load_setup_file(const std::string& path);

}  // namespace mountscreen
