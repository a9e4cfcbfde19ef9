// Runs gnuplot on a script, for the plots terminus draws.
#pragma once

#include <string>

namespace terminus {

// Writes `script` to a temporary file and runs gnuplot on it; throws std::runtime_error
// with gnuplot's messages if it is missing or fails. The script writes its own output.
void run_gnuplot(const std::string& script);

// "'file'" quoted for gnuplot, with quotes in the name escaped.
std::string gnuplot_quote(const std::string& text);

}  // namespace terminus
