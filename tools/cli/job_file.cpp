#include "job_file.hpp"

#include <toml++/toml.h>

#include <cstdio>
#include <fstream>

#include "rotorsweep/error.hpp"

namespace rotorsweep {

namespace {

std::string scalar_text(const toml::node& n, const std::string& where) {
  if (auto s = n.as_string()) return s->get();
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto f = n.as_floating_point()) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", f->get());
    return buf;
  }
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto a = n.as_array()) {
    std::string out;
    for (const auto& e : *a) {
      if (!out.empty()) out += ',';
      out += scalar_text(e, where);
    }
    return out;
  }
  throw input_error(where + ": unsupported value type");
}

std::string dashed(std::string k) {
  for (auto& c : k)
    if (c == '_') c = '-';
  return k;
}

}  // namespace

std::vector<std::string> config_tokens(const std::string& path, const std::string& subcommand,
                                       const std::function<bool(const std::string&)>& is_option,
                                       const std::function<bool(const std::string&)>& is_flag) {
  if (!std::ifstream(path)) throw input_error(field("config") + " " + path + ": cannot open the file");
  toml::table tbl;
  try {
    tbl = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw input_error("config " + path + ":" + std::to_string(b.line) + ": " + std::string(e.description()));
  } catch (const std::exception& e) {
    throw input_error("config " + path + ": " + e.what());
  }
  std::vector<std::string> out;
  auto where = [&](const toml::node& n, const std::string& key) {
    return "config " + path + ":" + std::to_string(n.source().begin.line) + ": '" + key + "'";
  };
  auto add_options = [&](const toml::table& t, const std::string& scope) {
    for (auto&& [k, v] : t) {
      const std::string key(k.str());
      if (v.is_table()) continue;
      const std::string opt = dashed(key);
      if (opt == "config") throw input_error(where(v, key) + ": a job file cannot name another job file");
      if (!is_option(opt))
        throw input_error(where(v, key) + " is not an option of '" + subcommand + "'" +
                          (scope.empty() ? "" : " (in [" + scope + "])"));
      if (is_flag(opt)) {
        const auto b = v.as_boolean();
        if (!b) throw input_error(where(v, key) + " must be true or false");
        if (b->get()) out.push_back("--" + opt);
        continue;
      }
      if (opt == "set" && v.is_array()) {
        for (const auto& e : *v.as_array()) out.insert(out.end(), {"--set", scalar_text(e, where(v, key))});
        continue;
      }
      out.push_back("--" + opt);
      out.push_back(scalar_text(v, where(v, key)));
    }
  };
  add_options(tbl, "");
  for (auto&& [k, v] : tbl) {
    const std::string key(k.str());
    if (!v.is_table()) continue;
    const auto& t = *v.as_table();
    if (key == "model") {
      for (auto&& [mk, mv] : t) {
        if (mv.is_table())
          throw input_error(where(mv, std::string(mk.str())) + ": nested tables are not allowed in [model]");
        if (mk.str() == "name") {  // which model: `--model` (a key `model` would clash with the table)
          out.insert(out.end(), {"--model", scalar_text(mv, where(mv, "name"))});
          continue;
        }
        out.push_back("--set");
        out.push_back(std::string(mk.str()) + "=" + scalar_text(mv, where(mv, std::string(mk.str()))));
      }
    } else if (key == subcommand) {
      add_options(t, key);
    } else if (key != "bifurcation" && key != "lyapunov" && key != "map" && key != "bench" && key != "info") {
      throw input_error(where(v, key) + ": unknown table (known: [model] and one per subcommand)");
    }
  }
  return out;
}

}  // namespace rotorsweep
