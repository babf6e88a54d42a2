#include "engram/runtime/config.hpp"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

namespace engram {
namespace {

const char* type_name(ValueType t) {
  switch (t) {
    case ValueType::Int: return "an integer";
    case ValueType::Double: return "a number";
    case ValueType::Bool: return "true or false";
    case ValueType::String: return "a string";
    case ValueType::IntList: return "a list of integers";
  }
  return "?";
}

std::string expected(const ConfigField& f) {
  std::string s = type_name(f.type);
  if (f.has_range) {
    if (f.type == ValueType::Double) s += fmt::format(" in [{}, {}]", f.min, f.max);
    else s += fmt::format(" in [{}, {}]", static_cast<long long>(f.min), static_cast<long long>(f.max));
  }
  if (!f.choices.empty()) {
    s = "one of ";
    for (std::size_t i = 0; i < f.choices.size(); ++i) s += (i ? ", " : "") + f.choices[i];
  }
  return s;
}

std::string trim(std::string s) {
  auto ws = [](unsigned char c) { return std::isspace(c) != 0; };
  s.erase(s.begin(), std::find_if_not(s.begin(), s.end(), ws));
  s.erase(std::find_if_not(s.rbegin(), s.rend(), ws).base(), s.end());
  return s;
}

bool parse_int(const std::string& s, std::int64_t& out) {
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && !s.empty();
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  try {
    std::size_t pos = 0;
    out = std::stod(s, &pos);
    return pos == s.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

bool parse_bool(const std::string& s, bool& out) {
  if (s == "true" || s == "yes" || s == "on" || s == "1") out = true;
  else if (s == "false" || s == "no" || s == "off" || s == "0") out = false;
  else return false;
  return true;
}

// Validates one textual value against its field; writes the normalised text.
Status check_value(const ConfigField& f, const std::string& text, const std::string& where, std::string& out) {
  auto fail = [&](const std::string& got) {
    return make_error(fmt::format("config error in {}: key '{}': expected {}, got '{}'", where, f.key, expected(f), got), 2);
  };
  const std::string v = trim(text);
  switch (f.type) {
    case ValueType::Int: {
      std::int64_t i = 0;
      if (!parse_int(v, i)) return fail(v);
      if (f.has_range && (static_cast<double>(i) < f.min || static_cast<double>(i) > f.max)) return fail(v);
      out = std::to_string(i);
      return {};
    }
    case ValueType::Double: {
      double d = 0;
      if (!parse_double(v, d)) return fail(v);
      if (f.has_range && (d < f.min || d > f.max)) return fail(v);
      out = v;
      return {};
    }
    case ValueType::Bool: {
      bool b = false;
      if (!parse_bool(v, b)) return fail(v);
      out = b ? "true" : "false";
      return {};
    }
    case ValueType::String:
      if (!f.choices.empty() && std::find(f.choices.begin(), f.choices.end(), v) == f.choices.end()) return fail(v);
      out = v;
      return {};
    case ValueType::IntList: {
      std::string norm;
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ',')) {
        std::int64_t i = 0;
        item = trim(item);
        if (!parse_int(item, i)) return fail(v);
        if (f.has_range && (static_cast<double>(i) < f.min || static_cast<double>(i) > f.max)) return fail(v);
        norm += (norm.empty() ? "" : ",") + std::to_string(i);
      }
      out = norm;
      return {};
    }
  }
  return fail(v);
}

std::string known_keys_under(const ConfigSchema& schema, const std::string& prefix) {
  std::set<std::string> names;
  for (const auto& f : schema.fields()) {
    if (prefix.empty() || f.key.rfind(prefix + ".", 0) == 0) {
      std::string rest = prefix.empty() ? f.key : f.key.substr(prefix.size() + 1);
      names.insert(rest.substr(0, rest.find('.')));
    }
  }
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool is_section(const ConfigSchema& schema, const std::string& key) {
  return std::any_of(schema.fields().begin(), schema.fields().end(),
                     [&](const ConfigField& f) { return f.key.rfind(key + ".", 0) == 0; });
}

Status unknown_key(const ConfigSchema& schema, const std::string& key, const std::string& where) {
  if (auto why = schema.left_out(key); !why.empty())
    return make_error(fmt::format("config error in {}: key '{}' {}", where, key, why), 2);
  const auto dot = key.rfind('.');
  const std::string parent = dot == std::string::npos ? "" : key.substr(0, dot);
  return make_error(fmt::format("config error in {}: unknown key '{}' (known keys{}: {})", where, key,
                                parent.empty() ? "" : " under '" + parent + "'", known_keys_under(schema, parent)),
                    2);
}

Status walk(const ConfigSchema& schema, const YAML::Node& node, const std::string& prefix, const std::string& where,
            std::map<std::string, std::string>& values) {
  if (!node.IsMap()) {
    return make_error(fmt::format("config error in {}: {} must be a mapping of keys to values", where,
                                  prefix.empty() ? "the document" : "'" + prefix + "'"), 2);
  }
  for (const auto& kv : node) {
    const std::string name = kv.first.as<std::string>();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    const ConfigField* f = schema.find(key);
    if (!f) {
      if (is_section(schema, key)) {
        if (auto st = walk(schema, kv.second, key, where, values); !st) return st;
        continue;
      }
      return unknown_key(schema, key, where);
    }
    std::string text;
    if (f->type == ValueType::IntList && kv.second.IsSequence()) {
      for (const auto& item : kv.second) text += (text.empty() ? "" : ",") + item.as<std::string>();
    } else if (kv.second.IsScalar()) {
      text = kv.second.as<std::string>();
    } else if (kv.second.IsNull()) {
      text = "";
    } else {
      return make_error(fmt::format("config error in {}: key '{}': expected {}, got a {}", where, key, expected(*f),
                                    kv.second.IsMap() ? "mapping" : "list"), 2);
    }
    std::string norm;
    if (auto st = check_value(*f, text, where, norm); !st) return st;
    values[key] = norm;
  }
  return {};
}

}  // namespace

ConfigSchema& ConfigSchema::add(ConfigField f) {
  auto it = std::find_if(fields_.begin(), fields_.end(), [&](const ConfigField& g) { return g.key == f.key; });
  if (it != fields_.end()) *it = std::move(f);
  else fields_.push_back(std::move(f));
  return *this;
}
ConfigSchema& ConfigSchema::add_int(std::string key, std::int64_t def, std::int64_t min, std::int64_t max, std::string help) {
  return add({std::move(key), ValueType::Int, std::to_string(def), static_cast<double>(min), static_cast<double>(max), true, {}, std::move(help), {}});
}
ConfigSchema& ConfigSchema::add_double(std::string key, double def, double min, double max, std::string help) {
  return add({std::move(key), ValueType::Double, fmt::format("{}", def), min, max, true, {}, std::move(help), {}});
}
ConfigSchema& ConfigSchema::add_bool(std::string key, bool def, std::string help) {
  return add({std::move(key), ValueType::Bool, def ? "true" : "false", 0, 0, false, {}, std::move(help), {}});
}
ConfigSchema& ConfigSchema::add_string(std::string key, std::string def, std::string help, std::vector<std::string> choices) {
  return add({std::move(key), ValueType::String, std::move(def), 0, 0, false, std::move(choices), std::move(help), {}});
}
ConfigSchema& ConfigSchema::add_int_list(std::string key, std::string def_csv, std::int64_t min, std::int64_t max, std::string help) {
  return add({std::move(key), ValueType::IntList, std::move(def_csv), static_cast<double>(min), static_cast<double>(max), true, {}, std::move(help), {}});
}
const ConfigField* ConfigSchema::find(const std::string& key) const {
  auto it = std::find_if(fields_.begin(), fields_.end(), [&](const ConfigField& f) { return f.key == key; });
  return it == fields_.end() ? nullptr : &*it;
}
std::string ConfigSchema::describe() const {
  std::string s;
  for (const auto& f : fields_) {
    s += fmt::format("  {:<28} {} (default: {}){}{}\n", f.key, expected(f),
                     f.default_value.empty() ? "\"\"" : f.default_value, f.help.empty() ? "" : "\n      ", f.help);
  }
  std::map<std::string, std::string> by_kind;  // "selector=kind" -> its keys
  for (const auto& [key, kind] : left_out_) by_kind[kind] += (by_kind[kind].empty() ? "" : ", ") + key;
  for (const auto& [kind, keys] : by_kind) s += fmt::format("\nWith {} (not chosen), also: {}\n", kind, keys);
  return s;
}

ConfigSchema& ConfigSchema::reference_default(const std::string& key, std::string text) {
  for (auto& f : fields_)
    if (f.key == key) f.reference_default = std::move(text);
  return *this;
}

std::string ConfigSchema::reference(const std::string& strip) const {
  auto cell = [&](std::string t) {
    if (!strip.empty())
      for (std::size_t at; (at = t.find(strip + "/")) != std::string::npos;) t.erase(at, strip.size() + 1);
    for (std::size_t at = 0; (at = t.find('|', at)) != std::string::npos; at += 2) t.replace(at, 1, "\\|");
    return t;
  };
  std::string s = "| key | type | default | applies with | meaning |\n|---|---|---|---|---|\n";
  auto rows = [&](const std::vector<ConfigField>& fields, const std::string& with) {
    for (const auto& f : fields)
      s += fmt::format("| `{}` | {} | {} | {} | {} |\n", f.key, cell(expected(f)),
                       f.reference_default.empty() ? "`" + cell(f.default_value) + "`" : cell(f.reference_default),
                       with.empty() ? "any" : "`" + with + "`", cell(f.help));
  };
  rows(fields_, "");
  for (const auto& k : kinds_) {
    ConfigSchema theirs;
    k.add(theirs);
    rows(theirs.fields_, k.selector + "=" + k.kind);
  }
  return s;
}

ConfigSchema& ConfigSchema::add_keys_for(std::string selector, std::string kind, std::function<void(ConfigSchema&)> add) {
  kinds_.push_back({std::move(selector), std::move(kind), std::move(add)});
  return *this;
}

ConfigSchema ConfigSchema::every_key() const {
  ConfigSchema all;
  all.fields_ = fields_;
  for (const auto& k : kinds_) k.add(all);
  return all;
}

namespace {
// KIND of a selector's value KIND or KIND:ARG.
std::string kind_of(const std::string& value) { return value.substr(0, value.find(':')); }
}  // namespace

ConfigSchema ConfigSchema::chosen(const std::map<std::string, std::string>& values) const {
  ConfigSchema out;
  out.fields_ = fields_;
  auto value_of = [&](const std::string& selector) {
    if (auto it = values.find(selector); it != values.end()) return it->second;
    const ConfigField* f = find(selector);
    return f ? f->default_value : std::string{};
  };
  std::vector<const KindKeys*> not_chosen;
  for (const auto& k : kinds_) {
    const std::string v = value_of(k.selector);
    out.chosen_values_[k.selector] = v;
    if (kind_of(v) == k.kind) k.add(out);
    else not_chosen.push_back(&k);
  }
  for (const auto* k : not_chosen) {
    ConfigSchema theirs;
    k->add(theirs);
    for (const auto& f : theirs.fields_)
      if (!out.find(f.key)) out.left_out_.emplace(f.key, k->selector + "=" + k->kind);
  }
  return out;
}

std::string ConfigSchema::left_out(const std::string& key) const {
  auto explain = [&](const std::string& kind) {
    const std::string selector = kind.substr(0, kind.find('='));
    const auto v = chosen_values_.find(selector);
    return fmt::format("applies only with {} ({} is '{}')", kind, selector, v == chosen_values_.end() ? "" : v->second);
  };
  if (auto it = left_out_.find(key); it != left_out_.end()) return explain(it->second);
  for (const auto& [k, kind] : left_out_)  // a section of them: "render:" in a YAML file
    if (k.rfind(key + ".", 0) == 0) return explain(kind);
  return {};
}

const std::string& Config::raw(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("config key not in schema: " + key);
  return it->second;
}
std::int64_t Config::get_int(const std::string& key) const { return std::stoll(raw(key)); }
double Config::get_double(const std::string& key) const { return std::stod(raw(key)); }
bool Config::get_bool(const std::string& key) const { return raw(key) == "true"; }
const std::string& Config::get_string(const std::string& key) const { return raw(key); }
std::vector<std::int64_t> Config::get_int_list(const std::string& key) const {
  std::vector<std::int64_t> out;
  std::stringstream ss(raw(key));
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stoll(item));
  return out;
}
std::string Config::dump() const {
  std::string s;
  for (const auto& [k, v] : values_) s += k + ": " + v + "\n";
  return s;
}

Result<Config> load_config_text(const ConfigSchema& schema, const std::string& yaml, const std::string& name,
                                const std::vector<std::string>& sets) {
  if (schema.has_kinds()) {
    // Which kinds are chosen is read with every key offered; then the
    // config is read again with only the chosen kinds' keys.
    auto first = load_config_text(schema.every_key(), yaml, name, sets);
    if (!first) return first;
    return load_config_text(resolve_kinds(schema, first.value()), yaml, name, sets);
  }
  Config cfg;
  cfg.source_ = name;
  for (const auto& f : schema.fields()) cfg.values_[f.key] = f.default_value;
  if (!yaml.empty()) {
    YAML::Node root;
    try {
      root = YAML::Load(yaml);
    } catch (const YAML::Exception& e) {
      return make_error(fmt::format("config error in {}: not valid YAML: {} (line {}, column {})", name, e.msg,
                                    e.mark.line + 1, e.mark.column + 1), 2);
    }
    if (!root.IsNull()) {
      try {
        if (auto st = walk(schema, root, "", name, cfg.values_); !st) return st.error();
      } catch (const YAML::Exception& e) {
        // A key that is itself a list or mapping, or a list item that is not
        // a plain value: valid YAML, but no config.
        return make_error(fmt::format("config error in {}: line {}, column {}: expected plain keys and values ({})", name,
                                      e.mark.line + 1, e.mark.column + 1, e.msg), 2);
      }
    }
  }
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      return make_error(fmt::format("config error in --set: '{}' is not key=value", s), 2);
    }
    const std::string key = trim(s.substr(0, eq));
    const ConfigField* f = schema.find(key);
    if (!f) {
      if (auto st = unknown_key(schema, key, "--set"); !st) return st.error();
    }
    std::string norm;
    if (auto st = check_value(*f, s.substr(eq + 1), "--set", norm); !st) return st.error();
    cfg.values_[key] = norm;
  }
  return cfg;
}

ConfigSchema resolve_kinds(const ConfigSchema& schema, const Config& cfg) {
  std::map<std::string, std::string> values;
  for (const auto& f : schema.fields())
    if (f.type == ValueType::String) values[f.key] = cfg.get_string(f.key);
  return schema.chosen(values);
}

Result<Config> load_config(const ConfigSchema& schema, const std::string& file, const std::vector<std::string>& sets) {
  std::string text;
  if (!file.empty()) {
    std::FILE* fp = std::fopen(file.c_str(), "rb");
    if (!fp) return make_error(fmt::format("config error: cannot read {}: {}", file, std::strerror(errno)), 2);
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, fp)) > 0) text.append(buf, n);
    std::fclose(fp);
  }
  return load_config_text(schema, text, file.empty() ? "defaults" : file, sets);
}

}  // namespace engram
