// The pieces of a job's identity (the JSON a folder's manifest keeps and a resume compares):
// every setting that changes a result byte, numbers exact to the last bit. Internal to host/.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "rotorsweep/bifurcation.hpp"
#include "rotorsweep/params.hpp"
#include "rotorsweep/sweep.hpp"

namespace rotorsweep::detail {

std::string number_text(double v);
// FNV-1a, 64 bits: job identities and the checksums of tile and part files.
std::uint64_t fnv1a(std::string_view bytes);
nlohmann::ordered_json axis_json(const axis_spec& a);
// The base parameters as given (pinned derived names too).
nlohmann::ordered_json params_identity(const param_set& s);
nlohmann::ordered_json starts_identity(const start_settings& s);

}  // namespace rotorsweep::detail
