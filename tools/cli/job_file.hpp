/// \file
/// TOML job files: every CLI option is a key (`steps_per_rev = 2048` or `steps-per-rev`),
/// model parameters go in a [model] table, and a table named after the subcommand holds keys
/// for that subcommand only. Options on the command line override the file.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace rotorsweep {

/// Translates a job file into command-line tokens for `subcommand` ("--steps-per-rev",
/// "2048", "--set", "y0=0.0100001", ...). is_option("steps-per-rev") tells whether the
/// subcommand knows an option and is_flag whether it takes no value. input_error on a parse
/// error or an unknown key, naming the file and line.
std::vector<std::string> config_tokens(const std::string& path, const std::string& subcommand,
                                       const std::function<bool(const std::string&)>& is_option,
                                       const std::function<bool(const std::string&)>& is_flag);

}  // namespace rotorsweep
